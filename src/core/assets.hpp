// Locating the shared assets (Candide-3, faces, video, heads, FAP files) that facedrive reads in place.
// The root is $FACEDRIVE_ASSETS when set, else ../shared/assets beside the repository root.
#pragma once

#include <filesystem>
#include <string_view>

namespace facedrive
{

// The assets root directory (not checked for existence).
[[nodiscard]] std::filesystem::path assets_root();

// assets_root() / relative, which must exist; otherwise throws Error naming the path tried and
// FACEDRIVE_ASSETS.
[[nodiscard]] std::filesystem::path asset_path(std::string_view relative);

} // namespace facedrive
