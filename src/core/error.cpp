#include "core/error.hpp"

#include <string_view>

namespace facedrive
{
namespace
{
std::string short_source_path(std::string_view path)
{
    const auto pos = path.rfind("/src/");
    return std::string(pos == std::string_view::npos ? path : path.substr(pos + 1));
}
} // namespace

Error::Error(const std::string& message, SourceLocation where)
    : std::runtime_error(message),
      thrown_at_(short_source_path(where.file_name()) + ":" + std::to_string(where.line()))
{
}

std::string at_file_line(const std::filesystem::path& file, std::size_t line, const std::string& message)
{
    std::string out = file.string();
    if (line > 0)
    {
        out += ":" + std::to_string(line);
    }
    return out + ": " + message;
}

} // namespace facedrive
