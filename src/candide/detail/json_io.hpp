// Internal: reading the candide data files (JSON, opened with core/json_file.hpp): a surface point entry
// ("vertex": v, or "vertices": [...] with optional "weights") with errors that name the file and the entry.
#pragma once

#include "candide/surface_point.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace facedrive::candide::detail
{

// Reads the surface point of `entry`; `where` ("FILE: entry 12") prefixes error messages.
[[nodiscard]] SurfacePoint read_surface_point(const nlohmann::json& entry, int vertex_count,
                                              const std::string& where);

} // namespace facedrive::candide::detail
