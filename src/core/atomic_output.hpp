// Output files that appear whole or not at all: write to a temporary name beside the target (same
// extension, so writers that pick a format by extension still work), then rename onto the target on
// commit(). If commit() is never reached (an exception), the temporary file is removed; so it is when the
// process is stopped by SIGINT, SIGTERM or SIGHUP once remove_temporaries_on_signals() has been called
// (the CLI does, first thing), and with SIGXFSZ ignored a file-size limit fails the write cleanly.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>

namespace facedrive
{

class AtomicOutput
{
public:
    explicit AtomicOutput(std::filesystem::path target);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    // Where to write now ("DIR/.NAME.tmp-PID.EXT").
    [[nodiscard]] const std::filesystem::path& temp_path() const noexcept { return temp_; }
    [[nodiscard]] const std::filesystem::path& target_path() const noexcept { return target_; }

    // Renames the temporary file onto the target; throws Error if it is missing or the rename fails.
    void commit();

private:
    std::filesystem::path target_;
    std::filesystem::path temp_;
    bool committed_ = false;
};

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every AtomicOutput's temporary file still
// open, then end the process by the same signal (default action); ignores SIGXFSZ so that exceeding a
// file-size limit (ulimit -f) makes the write fail with EFBIG (an Error) instead of killing the process.
// A handler a command installs later for SIGINT (live's stop request) takes precedence while it is set.
void remove_temporaries_on_signals();

// Writes a file atomically through a stream (binary mode); throws Error naming the file on failure.
void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(std::ostream&)>& write);

} // namespace facedrive
