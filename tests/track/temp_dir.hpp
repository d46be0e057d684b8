// Test helper: an empty scratch folder $TMPDIR/facedrive_track_NAME (removed and recreated).
#pragma once

#include <filesystem>
#include <string>

namespace facedrive::track::test_util
{

inline std::filesystem::path fresh_dir(const std::string& name)
{
    const auto dir = std::filesystem::temp_directory_path() / ("facedrive_track_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

} // namespace facedrive::track::test_util
