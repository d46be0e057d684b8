#include "core/atomic_output.hpp"

#include "core/error.hpp"

#include <array>
#include <atomic>
#include <csignal>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace facedrive
{
namespace
{
// The temporary files of the AtomicOutputs alive now, for the signal handler: slots of C strings owned by
// those objects (their temp_ paths never change), claimed and released without locks. A process with more
// than this many open outputs at once only loses the clean-up of the extra ones.
std::array<std::atomic<const char*>, 64> live_temporaries{};

void track_temporary(const char* path)
{
    for (auto& slot : live_temporaries)
    {
        const char* expected = nullptr;
        if (slot.compare_exchange_strong(expected, path))
        {
            return;
        }
    }
}

void untrack_temporary(const char* path)
{
    for (auto& slot : live_temporaries)
    {
        const char* expected = path;
        if (slot.compare_exchange_strong(expected, nullptr))
        {
            return;
        }
    }
}

extern "C" void remove_temporaries_and_reraise(int signal_number)
{
    for (auto& slot : live_temporaries)
    {
        if (const char* path = slot.load(); path != nullptr)
        {
            ::unlink(path); // async-signal-safe
        }
    }
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
}
} // namespace

void remove_temporaries_on_signals()
{
    struct sigaction action
    {
    };
    action.sa_handler = &remove_temporaries_and_reraise;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    for (const int signal_number : {SIGINT, SIGTERM, SIGHUP})
    {
        ::sigaction(signal_number, &action, nullptr);
    }
    std::signal(SIGXFSZ, SIG_IGN);
}

AtomicOutput::AtomicOutput(std::filesystem::path target) : target_(std::move(target))
{
    auto dir = target_.parent_path();
    if (!dir.empty() && !std::filesystem::exists(dir))
    {
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec)
        {
            throw Error("cannot create folder " + dir.string() + " for " + target_.string() + ": " +
                        ec.message());
        }
    }
    const auto name =
        "." + target_.stem().string() + ".tmp-" + std::to_string(::getpid()) + target_.extension().string();
    temp_ = dir.empty() ? std::filesystem::path(name) : dir / name;
    track_temporary(temp_.c_str());
}

AtomicOutput::~AtomicOutput()
{
    untrack_temporary(temp_.c_str());
    if (!committed_)
    {
        std::error_code ec;
        std::filesystem::remove(temp_, ec);
    }
}

void AtomicOutput::commit()
{
    if (!std::filesystem::exists(temp_))
    {
        throw Error("nothing was written for " + target_.string());
    }
    std::error_code ec;
    std::filesystem::rename(temp_, target_, ec); // a signal after this finds no temporary to remove
    if (ec)
    {
        throw Error("cannot move " + temp_.string() + " to " + target_.string() + ": " + ec.message());
    }
    committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(std::ostream&)>& write)
{
    AtomicOutput out(target);
    {
        std::ofstream stream(out.temp_path(), std::ios::binary | std::ios::trunc);
        if (!stream)
        {
            throw Error("cannot open " + target.string() + " for writing");
        }
        write(stream);
        stream.flush();
        if (!stream)
        {
            throw Error("failed while writing " + target.string() + " (disk full?)");
        }
    }
    out.commit();
}

} // namespace facedrive
