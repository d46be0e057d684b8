// What the facedrive server answers to a GET: URL paths mapped onto files (exact routes, then folders
// mounted under a URL prefix, the longest prefix first), safely (no "..", no escape from a mounted
// folder through links), with the content type from the extension and single byte ranges (so browsers
// can seek in videos). Pure functions of the request and the file system, tested without sockets.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace facedrive::serve
{

struct FileRoute
{
    std::string url; // exact path, e.g. "/head.afm.glb"
    std::filesystem::path file;
};

struct FolderMount
{
    std::string url_prefix; // e.g. "/web/" or "/"
    std::filesystem::path folder;
};

struct Routes
{
    std::vector<FileRoute> files;
    std::vector<FolderMount> folders;
};

// The file a request target ("/web/index.html?x=1") names, or nullopt (not found, or refused: a ".."
// segment, a percent-decoding error, a path that leaves its folder). A folder path gives its index.html.
[[nodiscard]] std::optional<std::filesystem::path> resolve_target(const Routes& routes,
                                                                  std::string_view target);

// "text/html; charset=utf-8", "model/gltf-binary", ...; "application/octet-stream" when unknown.
[[nodiscard]] std::string_view content_type(const std::filesystem::path& file);

// A single "bytes=first-last" / "bytes=first-" / "bytes=-suffix" range of a file of `size` bytes, as
// [first, last]; nullopt when the header is absent or not one satisfiable range.
struct ByteRange
{
    std::uint64_t first = 0, last = 0;
};
[[nodiscard]] std::optional<ByteRange> parse_byte_range(std::string_view header, std::uint64_t size);

// The web player's folder: $FACEDRIVE_WEB when set, else the source tree's web/ compiled in at build time
// (not checked for existence).
[[nodiscard]] std::filesystem::path web_root();

} // namespace facedrive::serve
