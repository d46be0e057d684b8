#include "core/atomic_output.hpp"

#include "core/error.hpp"

#include <fstream>
#include <system_error>
#include <unistd.h>

namespace facedrive
{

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
}

AtomicOutput::~AtomicOutput()
{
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
    std::filesystem::rename(temp_, target_, ec);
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
