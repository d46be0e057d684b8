// A head description (docs/head-format.md): which mesh, how its model frame maps into the MPEG-4 face
// frame (MPEG4_FBA.md section 0: +Y up, +Z gaze toward the viewer, +X the face's own left), where each
// MPEG-4 feature point (FDP, section 3) lies on the mesh (a vertex or a point on a triangle) and how it was
// obtained, and the vertex sets of the anatomical parts. JSON on disk; written atomically.
#pragma once

#include "head/mesh.hpp"
#include "mpeg4/fapu.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace facedrive::head
{

// face = rotation * (model - origin). Positions stay in model units; metres_per_unit says what a unit is.
struct FaceFrame
{
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity(); // model axes -> face axes (orthonormal, det +1)
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();       // model point mapped to the face-frame origin
    double metres_per_unit = 1.0;                           // e.g. 0.01 for a mesh in centimetres

    [[nodiscard]] Eigen::Vector3d to_face(const Eigen::Vector3d& model) const
    {
        return rotation * (model - origin);
    }
    [[nodiscard]] Eigen::Vector3d to_model(const Eigen::Vector3d& face) const
    {
        return rotation.transpose() * face + origin;
    }
};

// Where a feature point sits: a mesh vertex, or a point on a triangle given by barycentric weights.
struct FdpLocation
{
    std::optional<std::uint32_t> vertex; // set: the point is this vertex
    std::uint32_t triangle = 0;          // else: this triangle (index into Mesh::triangles columns)
    Eigen::Vector3d barycentric = Eigen::Vector3d(1, 0, 0); // weights of its 3 corners, summing to 1
    // How it was obtained: "manual", "landmark" (lifted iBUG point), "derived" (rule over landmarks),
    // "part" (from a part's geometry, e.g. the front of an eyeball), "geometry" (extreme of the surface),
    // "mirror" (the partner mirrored through the midline). Free text is accepted.
    std::string method = "manual";
    std::string note; // e.g. "ibug 8" or "midpoint of ibug 61, 62"
};

// Named vertex sets. Canonical names: skin, upper_teeth, lower_teeth, tongue, left_eyeball, right_eyeball,
// eyelashes (left/right: the face's own). A set is the union of whole mesh parts and explicit vertices.
struct PartSpec
{
    std::vector<std::string> mesh_parts; // MeshPart names
    std::vector<std::uint32_t> vertices; // sorted, unique
    std::string note;
};

struct HeadDescription
{
    std::filesystem::path mesh;    // as written: absolute, relative to the JSON file, or "assets:..."
    std::filesystem::path texture; // optional diffuse texture overriding the mesh's (same rules)
    bool texture_flip_v = false;   // texture authored with v = 0 at the top (flip the mesh's v)
    std::string name;
    FaceFrame frame;
    std::map<std::string, FdpLocation> fdps; // "3.5" -> location (names validated against mpeg4::fdp_table)
    std::map<std::string, PartSpec> parts;
    std::vector<std::string>
        hidden_mesh_parts; // drawn by no renderer (e.g. transparent eye-occlusion shells)
    std::string note;
    std::filesystem::path source_file; // the JSON it was read from (not written); base for relative paths
};

inline constexpr const char* canonical_part_names[] = {
    "skin", "upper_teeth", "lower_teeth", "tongue", "left_eyeball", "right_eyeball", "eyelashes"};

// Throws Error "FILE: entry: what is wrong" on a parse error, an unknown FDP name, a bad frame (not a
// rotation, non-positive unit), barycentric weights not summing to 1, an unknown key type.
[[nodiscard]] HeadDescription load_head_description(const std::filesystem::path& path);
// The same from the JSON text; `source` names it in errors and is the base for relative paths.
[[nodiscard]] HeadDescription parse_head_description(std::string_view text,
                                                     const std::filesystem::path& source);
// Atomic. Relative paths are written as given (relative to the JSON's directory).
void save_head_description(const std::filesystem::path& path, const HeadDescription& description);

// The mesh file: "assets:REL" -> facedrive::asset_path(REL); relative -> beside source_file (or `base_dir`
// when given); absolute as is.
[[nodiscard]] std::filesystem::path resolve_head_path(const HeadDescription& description,
                                                      const std::filesystem::path& path);

// How to write `file` into a description saved at `description_path`: "assets:REL" when it lies under
// facedrive::assets_root(), else relative to the description's folder (absolute if on another root).
[[nodiscard]] std::filesystem::path portable_path(const std::filesystem::path& file,
                                                  const std::filesystem::path& description_path);

// Loads and validates the mesh of a description (and applies its texture override). Throws Error when an
// FDP or part index does not fit the mesh or a mesh part name is unknown.
[[nodiscard]] Mesh load_head_mesh(const HeadDescription& description);
void check_description_fits(const HeadDescription& description, const Mesh& mesh);

// Position of one FDP in model coordinates, and all known FDPs in the MPEG-4 face frame (model units).
[[nodiscard]] Eigen::Vector3d fdp_model_position(const FdpLocation& location, const Mesh& mesh);
[[nodiscard]] mpeg4::FdpPositions fdp_positions(const HeadDescription& description, const Mesh& mesh);
// mpeg4::measure_fapu over fdp_positions (model units).
[[nodiscard]] mpeg4::FapuSet measure_head_fapu(const HeadDescription& description, const Mesh& mesh);

// Sorted unique vertices of a part (empty when the description has no such part).
[[nodiscard]] std::vector<std::uint32_t> part_vertices(const HeadDescription& description, const Mesh& mesh,
                                                       const std::string& part);

} // namespace facedrive::head
