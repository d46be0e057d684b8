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

class Error : public std::runtime_error
{
public:
    explicit Error(const std::string& message, std::source_location where = std::source_location::current());

    // "src/mpeg4/fap_file.cpp:123", the place in facedrive's source that threw.
    [[nodiscard]] const std::string& thrown_at() const noexcept { return thrown_at_; }

private:
    std::string thrown_at_;
};

// "FILE:LINE: message" for errors found at a line of a data file (line is 1-based; 0 leaves it out).
[[nodiscard]] std::string at_file_line(const std::filesystem::path& file, std::size_t line,
                                       const std::string& message);

} // namespace facedrive
