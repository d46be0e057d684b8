// Progress reporting for long library work. The library never prints: it calls the callback the caller
// passes in its options (the CLI draws a progress line with percentage and ETA on stderr).
#pragma once

#include <cstddef>
#include <functional>
#include <string_view>

namespace facedrive
{

// Called with the stage name, items done and items in all (total 0 when unknown).
using ProgressCallback = std::function<void(std::string_view stage, std::size_t done, std::size_t total)>;

// Calls callback if set; a no-op otherwise.
inline void report_progress(const ProgressCallback& callback, std::string_view stage, std::size_t done,
                            std::size_t total)
{
    if (callback)
    {
        callback(stage, done, total);
    }
}

} // namespace facedrive
