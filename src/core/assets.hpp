// Locating the shared assets (Candide-3, faces, video, heads, FAP files) that facedrive reads in place
// (root: $FACEDRIVE_ASSETS, else ../shared/assets beside the repository root), and facedrive's own data
// tables (root: $FACEDRIVE_DATA, else the repository's data/ folder).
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

// The repository's data/ folder (tables and landmark schemes shipped with facedrive): $FACEDRIVE_DATA
// when set, else the source tree's data/ compiled in at build time.
[[nodiscard]] std::filesystem::path data_root();

// data_root() / relative, which must exist; otherwise throws Error naming the path and FACEDRIVE_DATA.
[[nodiscard]] std::filesystem::path data_path(std::string_view relative);

} // namespace facedrive
