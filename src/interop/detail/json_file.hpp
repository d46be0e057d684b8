// Reading a JSON file of interop's data or calibration, with errors naming the file.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace facedrive::interop::detail
{

// Throws Error "FILE: ..." when the file cannot be read or is not JSON.
[[nodiscard]] nlohmann::json read_json(const std::filesystem::path& file);

} // namespace facedrive::interop::detail
