// Output files that appear whole or not at all: write to a temporary name beside the target (same
// extension, so writers that pick a format by extension still work), then rename onto the target on
// commit(). If commit() is never reached (an exception), the temporary file is removed.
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

// Writes a file atomically through a stream (binary mode); throws Error naming the file on failure.
void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(std::ostream&)>& write);

} // namespace facedrive
