// The Candide-3 wireframe face model (J. Ahlberg, "CANDIDE-3 - an updated parameterised face", report
// LiTH-ISY-R-2326, 2001; file format of candide3.wfm v3.1.6): 113 vertices in a normalised frontal frame
// (+X the face's own left, +Y up, +Z toward the viewer), 184 triangles, animation units (the action-unit
// vectors AUV0..AUV14 and the MPEG-4 FAP units with their FAPU) and shape units.
#pragma once

#include "mpeg4/fap_table.hpp"

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace facedrive::candide
{

// One shape or animation unit: a sparse displacement field over the vertices. Unit vectors are added as
// g += value * displacement (for FAP units value is in units of the whole FAPU distance, e.g. MNS0, so a
// FAP value v in the standard's 1/1024 units corresponds to value = v / 1024).
struct Unit
{
    std::string label;                   // "AUV11", "FAP3", or "" for shape units
    std::string name;                    // "Jaw drop (AU26/27)", "open_jaw", "Head height"
    std::optional<mpeg4::FapId> fap;     // set for the MPEG-4 FAP units
    std::optional<mpeg4::FapuKind> fapu; // the unit's FAPU line ("MNS", ...), when the file gives one
    std::vector<int> vertices;           // affected vertex per row (may repeat: rows add up)
    Eigen::Matrix3Xf displacements;      // one column per row of `vertices`
    std::size_t line = 0;                // 1-based line of the unit's count in the source file
};

struct Model
{
    Eigen::Matrix3Xf vertices;                 // 3 x 113 neutral (base) shape g-bar
    std::vector<std::array<int, 3>> triangles; // vertex ids as in the file (winding is mixed there)
    std::vector<Unit> animation_units;         // file order: AUVs first, then the FAP units
    std::vector<Unit> shape_units;
    Eigen::Matrix2Xf texture_coords; // empty unless the file's TEXTURE section has them
    std::filesystem::path source;

    [[nodiscard]] int vertex_count() const noexcept { return static_cast<int>(vertices.cols()); }

    // Index into animation_units of the unit with this label ("AUV11") or name ("open_jaw"); nullopt
    // when there is none.
    [[nodiscard]] std::optional<int> find_animation_unit(std::string_view label_or_name) const;
    [[nodiscard]] std::optional<int> find_shape_unit(std::string_view name) const;
    // Index into animation_units of the unit implementing FAP `id`; nullopt when Candide lacks it.
    [[nodiscard]] std::optional<int> find_fap_unit(mpeg4::FapId id) const;
};

// Parses a .wfm file. Tolerates comment lines ('#'), blank lines, CRLF and arbitrary (e.g. Latin-1) bytes
// in comments. Throws Error "FILE:LINE: what was expected" for malformed input (bad counts, non-numeric
// values, vertex ids out of range, missing sections, truncation).
[[nodiscard]] Model load_model(const std::filesystem::path& path);
[[nodiscard]] Model parse_model(std::istream& in, const std::filesystem::path& source_name);

// load_model(asset_path("candide/candide3.wfm")).
[[nodiscard]] Model load_default_model();

} // namespace facedrive::candide
