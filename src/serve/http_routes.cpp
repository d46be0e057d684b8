#include "serve/http_routes.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <system_error>

namespace facedrive::serve
{
namespace
{
namespace fs = std::filesystem;

int hex_digit(char c)
{
    if (c >= '0' && c <= '9')
    {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f')
    {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F')
    {
        return c - 'A' + 10;
    }
    return -1;
}

std::optional<std::string> percent_decode(std::string_view text)
{
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i)
    {
        if (text[i] != '%')
        {
            out += text[i];
            continue;
        }
        if (i + 2 >= text.size())
        {
            return std::nullopt;
        }
        const int hi = hex_digit(text[i + 1]), lo = hex_digit(text[i + 2]);
        if (hi < 0 || lo < 0 || (hi == 0 && lo == 0))
        {
            return std::nullopt;
        }
        out += static_cast<char>(hi * 16 + lo);
        i += 2;
    }
    return out;
}

// The part of `path` below the mount as a relative path, refusing ".." and empty tricks.
std::optional<fs::path> safe_relative(std::string_view rest)
{
    fs::path relative;
    std::size_t start = 0;
    while (start <= rest.size())
    {
        std::size_t end = rest.find('/', start);
        if (end == std::string_view::npos)
        {
            end = rest.size();
        }
        const std::string_view segment = rest.substr(start, end - start);
        if (segment == "..")
        {
            return std::nullopt;
        }
        if (!segment.empty() && segment != ".")
        {
            if (segment.find('\\') != std::string_view::npos)
            {
                return std::nullopt;
            }
            relative /= std::string(segment);
        }
        start = end + 1;
    }
    return relative;
}

bool inside(const fs::path& folder, const fs::path& file)
{
    std::error_code ec;
    const fs::path root = fs::weakly_canonical(folder, ec);
    if (ec)
    {
        return false;
    }
    const fs::path real = fs::weakly_canonical(file, ec);
    if (ec)
    {
        return false;
    }
    const auto [root_end, real_it] = std::mismatch(root.begin(), root.end(), real.begin(), real.end());
    return root_end == root.end();
}

} // namespace

fs::path web_root()
{
    const char* from_environment = std::getenv("FACEDRIVE_WEB");
    return from_environment != nullptr && *from_environment != '\0' ? fs::path(from_environment)
                                                                    : fs::path(FACEDRIVE_WEB_DIR);
}

std::optional<fs::path> resolve_target(const Routes& routes, std::string_view target)
{
    const auto query = target.find_first_of("?#");
    const auto decoded = percent_decode(target.substr(0, query));
    if (!decoded || decoded->empty() || decoded->front() != '/')
    {
        return std::nullopt;
    }
    const std::string& path = *decoded;
    for (const auto& route : routes.files)
    {
        if (route.url == path)
        {
            return route.file;
        }
    }
    const FolderMount* best = nullptr;
    for (const auto& mount : routes.folders)
    {
        const bool matches =
            path.starts_with(mount.url_prefix) ||
            (mount.url_prefix.ends_with('/') && path + "/" == mount.url_prefix); // "/web" for "/web/"
        if (matches && (best == nullptr || mount.url_prefix.size() > best->url_prefix.size()))
        {
            best = &mount;
        }
    }
    if (best == nullptr)
    {
        return std::nullopt;
    }
    const std::string_view rest =
        path.size() >= best->url_prefix.size() ? std::string_view(path).substr(best->url_prefix.size()) : "";
    const auto relative = safe_relative(rest);
    if (!relative)
    {
        return std::nullopt;
    }
    fs::path file = best->folder / *relative;
    std::error_code ec;
    if (fs::is_directory(file, ec))
    {
        file /= "index.html";
    }
    if (!fs::is_regular_file(file, ec) || !inside(best->folder, file))
    {
        return std::nullopt;
    }
    return file;
}

std::string_view content_type(const fs::path& file)
{
    std::string extension = file.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    static constexpr std::pair<std::string_view, std::string_view> types[] = {
        {".html", "text/html; charset=utf-8"},
        {".js", "text/javascript; charset=utf-8"},
        {".mjs", "text/javascript; charset=utf-8"},
        {".css", "text/css; charset=utf-8"},
        {".json", "application/json"},
        {".jsonl", "application/jsonl"},
        {".glb", "model/gltf-binary"},
        {".gltf", "model/gltf+json"},
        {".fap", "text/plain; charset=utf-8"},
        {".txt", "text/plain; charset=utf-8"},
        {".md", "text/plain; charset=utf-8"},
        {".png", "image/png"},
        {".jpg", "image/jpeg"},
        {".jpeg", "image/jpeg"},
        {".svg", "image/svg+xml"},
        {".mp4", "video/mp4"},
        {".webm", "video/webm"},
        {".aam", "application/octet-stream"},
    };
    for (const auto& [ext, type] : types)
    {
        if (extension == ext)
        {
            return type;
        }
    }
    return "application/octet-stream";
}

std::optional<ByteRange> parse_byte_range(std::string_view header, std::uint64_t size)
{
    constexpr std::string_view unit = "bytes=";
    if (!header.starts_with(unit) || size == 0)
    {
        return std::nullopt;
    }
    header.remove_prefix(unit.size());
    const auto dash = header.find('-');
    if (dash == std::string_view::npos || header.find(',') != std::string_view::npos)
    {
        return std::nullopt;
    }
    auto number = [](std::string_view text) -> std::optional<std::uint64_t>
    {
        std::uint64_t value = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || ec != std::errc() || end != text.data() + text.size())
        {
            return std::nullopt;
        }
        return value;
    };
    const std::string_view first_text = header.substr(0, dash), last_text = header.substr(dash + 1);
    if (first_text.empty()) // suffix: the last N bytes
    {
        const auto suffix = number(last_text);
        if (!suffix || *suffix == 0)
        {
            return std::nullopt;
        }
        return ByteRange{size - std::min(*suffix, size), size - 1};
    }
    const auto first = number(first_text);
    if (!first || *first >= size)
    {
        return std::nullopt;
    }
    if (last_text.empty())
    {
        return ByteRange{*first, size - 1};
    }
    const auto last = number(last_text);
    if (!last || *last < *first)
    {
        return std::nullopt;
    }
    return ByteRange{*first, std::min(*last, size - 1)};
}

} // namespace facedrive::serve
