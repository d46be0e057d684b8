// Reading and writing .aam model files (format: docs/aam-format.md). Writing is atomic; loading checks
// magic, version, checksum and every size, and throws Error naming the file and what is wrong for
// truncated, corrupted or wrong-version files.
#pragma once

#include "aam/model.hpp"

#include <filesystem>
#include <string>

namespace facedrive::aam
{

// Version 3 adds the optional landmark refinement section; version 2 files still load (without it).
inline constexpr std::uint32_t aam_format_version = 3;
inline constexpr std::uint32_t aam_oldest_readable_version = 2;

void save_model(const AamModel& model, const std::filesystem::path& file);
[[nodiscard]] AamModel load_model(const std::filesystem::path& file);

// The same through memory (the whole file's bytes), for tests and tools.
[[nodiscard]] std::string serialise_model(const AamModel& model);
[[nodiscard]] AamModel deserialise_model(const std::string& bytes, const std::string& name);

} // namespace facedrive::aam
