// facedrive::Error: the one exception type for I/O, parsing and validation failures.
// The message says what is wrong in the user's terms (file, line or entry, what was expected); the source
// location of the throw is kept apart so the CLI can show it without cluttering the message.
#pragma once

#include <filesystem>
#include <source_location>
#include <stdexcept>
#include <string>

namespace facedrive
{

#if defined(__cpp_lib_source_location)
using SourceLocation = std::source_location;
#else
// clang 14 (the sanitizer and fuzzing toolchain, scripts/sanitize.sh) with libstdc++ has no
// std::source_location (it needs __builtin_source_location); the same two queries from older builtins.
class SourceLocation
{
public:
    static constexpr SourceLocation current(const char* file = __builtin_FILE(),
                                            unsigned line = __builtin_LINE()) noexcept
    {
        SourceLocation where;
        where.file_ = file;
        where.line_ = line;
        return where;
    }
    [[nodiscard]] constexpr const char* file_name() const noexcept { return file_; }
    [[nodiscard]] constexpr unsigned line() const noexcept { return line_; }

private:
    const char* file_ = "";
    unsigned line_ = 0;
};
#endif

class Error : public std::runtime_error
{
public:
    explicit Error(const std::string& message, SourceLocation where = SourceLocation::current());

    // "src/mpeg4/fap_file.cpp:123", the place in facedrive's source that threw.
    [[nodiscard]] const std::string& thrown_at() const noexcept { return thrown_at_; }

private:
    std::string thrown_at_;
};

// "FILE:LINE: message" for errors found at a line of a data file (line is 1-based; 0 leaves it out).
[[nodiscard]] std::string at_file_line(const std::filesystem::path& file, std::size_t line,
                                       const std::string& message);

} // namespace facedrive
