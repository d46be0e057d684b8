// Test helper: a path in the scratch folder $TMPDIR/facedrive_afm_tests (created on first use).
#pragma once

#include <filesystem>
#include <string>

namespace facedrive::afm
{

inline std::filesystem::path temp_file(const std::string& name)
{
    const auto dir = std::filesystem::temp_directory_path() / "facedrive_afm_tests";
    std::filesystem::create_directories(dir);
    return dir / name;
}

} // namespace facedrive::afm
