// Internal: reading the candide data files (JSON): a surface point entry ("vertex": v, or "vertices":
// [...] with optional "weights"), file loading with errors that name the file and the entry.
#pragma once

#include "candide/surface_point.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace facedrive::candide::detail
{

// Parses and validates a JSON file; throws Error "FILE: ..." when it cannot be read or parsed.
[[nodiscard]] nlohmann::json read_json_file(const std::filesystem::path& path);

// Reads the surface point of `entry`; `where` ("FILE: entry 12") prefixes error messages.
[[nodiscard]] SurfacePoint read_surface_point(const nlohmann::json& entry, int vertex_count,
                                              const std::string& where);

} // namespace facedrive::candide::detail
