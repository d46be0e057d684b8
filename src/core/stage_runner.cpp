#include "core/stage_runner.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <mutex>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>

extern char** environ;

namespace facedrive
{
namespace fs = std::filesystem;

namespace
{
constexpr std::uint64_t fnv_offset = 1469598103934665603ull;
constexpr std::uint64_t fnv_prime = 1099511628211ull;

void fnv_mix(std::uint64_t& hash, const char* data, std::size_t size)
{
    for (std::size_t i = 0; i < size; ++i)
    {
        hash = (hash ^ static_cast<unsigned char>(data[i])) * fnv_prime;
    }
}

void hash_file_into(std::uint64_t& hash, const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in)
    {
        throw Error("cannot read " + file.string());
    }
    std::vector<char> buffer(1 << 16);
    while (in)
    {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        fnv_mix(hash, buffer.data(), static_cast<std::size_t>(in.gcount()));
    }
}

// While a stage runs, SIGINT/SIGTERM/SIGHUP sent to this process (a kill of `facedrive demo` alone, not of
// its process group) are passed on to the stage, so it can remove its temporary outputs; once the last
// running stage has ended, this process ends by the same signal (after its own clean-up handlers).
// Stages may run concurrently from several threads (the demo's lanes): each holds a slot for its pid.
constexpr std::size_t max_concurrent_children = 8;
std::array<std::atomic<pid_t>, max_concurrent_children> running_children{};
std::atomic<int> forwarded_signal{0};

extern "C" void forward_to_child(int signal_number)
{
    forwarded_signal.store(signal_number);
    for (auto& slot : running_children)
    {
        if (const pid_t child = slot.load(); child > 0)
        {
            ::kill(child, signal_number);
        }
    }
}

// Installed by the first concurrent stage, restored by the last.
class ForwardSignals
{
public:
    ForwardSignals()
    {
        const std::lock_guard lock(mutex());
        if (users()++ > 0)
        {
            return;
        }
        struct sigaction action
        {
        };
        action.sa_handler = &forward_to_child;
        sigemptyset(&action.sa_mask);
        for (std::size_t i = 0; i < signals_.size(); ++i)
        {
            ::sigaction(signals_[i], &action, &previous()[i]);
        }
    }
    ~ForwardSignals()
    {
        const std::lock_guard lock(mutex());
        if (--users() > 0)
        {
            return;
        }
        for (std::size_t i = 0; i < signals_.size(); ++i)
        {
            ::sigaction(signals_[i], &previous()[i], nullptr);
        }
        if (const int signal_number = forwarded_signal.exchange(0); signal_number != 0)
        {
            ::raise(signal_number); // now handled as before the stage started
        }
    }
    ForwardSignals(const ForwardSignals&) = delete;
    ForwardSignals& operator=(const ForwardSignals&) = delete;

private:
    static std::mutex& mutex()
    {
        static std::mutex m;
        return m;
    }
    static int& users()
    {
        static int count = 0;
        return count;
    }
    static std::array<struct sigaction, 3>& previous()
    {
        static std::array<struct sigaction, 3> actions{};
        return actions;
    }
    std::array<int, 3> signals_{SIGINT, SIGTERM, SIGHUP};
};

// A slot of running_children for one child while it runs.
class ChildSlot
{
public:
    explicit ChildSlot(pid_t pid)
    {
        for (auto& slot : running_children)
        {
            pid_t empty = 0;
            if (slot.compare_exchange_strong(empty, pid))
            {
                slot_ = &slot;
                return;
            }
        }
    }
    ~ChildSlot()
    {
        if (slot_ != nullptr)
        {
            slot_->store(0);
        }
    }
    ChildSlot(const ChildSlot&) = delete;
    ChildSlot& operator=(const ChildSlot&) = delete;

private:
    std::atomic<pid_t>* slot_ = nullptr;
};

int run_child(const std::vector<std::string>& command)
{
    std::vector<char*> argv;
    for (const auto& arg : command)
    {
        argv.push_back(const_cast<char*>(arg.c_str()));
    }
    argv.push_back(nullptr);
    const ForwardSignals forward;
    pid_t pid = 0;
    if (const int rc = ::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ); rc != 0)
    {
        throw Error("cannot start " + command[0] + ": " + std::strerror(rc));
    }
    const ChildSlot slot(pid);
    if (const int early = forwarded_signal.load(); early != 0)
    {
        ::kill(pid, early); // arrived between installing the handlers and knowing the child
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0)
    {
        if (errno != EINTR)
        {
            throw Error("lost track of child process " + command[0]);
        }
    }
    if (WIFEXITED(status))
    {
        return WEXITSTATUS(status);
    }
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string hex(std::uint64_t value)
{
    std::ostringstream out;
    out << std::hex << value;
    return out.str();
}
} // namespace

std::uint64_t content_hash(const fs::path& path)
{
    std::uint64_t hash = fnv_offset;
    if (fs::is_directory(path))
    {
        std::vector<fs::path> files;
        for (const auto& entry : fs::recursive_directory_iterator(path))
        {
            if (entry.is_regular_file())
            {
                files.push_back(entry.path());
            }
        }
        std::sort(files.begin(), files.end());
        for (const auto& file : files)
        {
            const auto relative = fs::relative(file, path).string();
            fnv_mix(hash, relative.data(), relative.size());
            hash_file_into(hash, file);
        }
        return hash;
    }
    if (!fs::exists(path))
    {
        throw Error("input not found: " + path.string());
    }
    hash_file_into(hash, path);
    return hash;
}

StageRunner::StageRunner(fs::path stamp_dir, std::string extra_key)
    : stamp_dir_(std::move(stamp_dir)), extra_key_(std::move(extra_key))
{
    fs::create_directories(stamp_dir_);
}

std::string StageRunner::stage_key(const Stage& stage) const
{
    std::uint64_t hash = fnv_offset;
    fnv_mix(hash, extra_key_.data(), extra_key_.size());
    for (const auto& arg : stage.command)
    {
        fnv_mix(hash, arg.data(), arg.size() + 1); // include the terminator so "a b" != "ab"
    }
    for (const auto& input : stage.inputs)
    {
        const auto input_hash = content_hash(input);
        fnv_mix(hash, reinterpret_cast<const char*>(&input_hash), sizeof input_hash);
    }
    return hex(hash);
}

StageOutcome StageRunner::run(const Stage& stage)
{
    const auto stamp_path = stamp_dir_ / (stage.name + ".stamp");
    const auto key = stage_key(stage);
    const bool outputs_present = std::all_of(stage.outputs.begin(), stage.outputs.end(),
                                             [](const fs::path& p) { return fs::exists(p); });
    if (outputs_present)
    {
        std::ifstream stamp(stamp_path);
        std::string recorded_key;
        double recorded_seconds = 0;
        if (stamp >> recorded_key >> recorded_seconds && recorded_key == key)
        {
            return {stage.name, true, recorded_seconds};
        }
    }
    fs::remove(stamp_path);
    const auto start = std::chrono::steady_clock::now();
    const int status = run_child(stage.command);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (status != 0)
    {
        throw Error("stage '" + stage.name + "' failed (exit status " + std::to_string(status) + ")");
    }
    for (const auto& output : stage.outputs)
    {
        if (!fs::exists(output))
        {
            throw Error("stage '" + stage.name + "' did not write " + output.string());
        }
    }
    write_file_atomically(stamp_path, [&](std::ostream& out) { out << key << ' ' << seconds << '\n'; });
    return {stage.name, false, seconds};
}

} // namespace facedrive
