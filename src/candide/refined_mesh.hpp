// The AAM mesh refined for a landmark scheme (issue 15): Candide-3 with a vertex added on an edge wherever
// the scheme puts a landmark part-way along that edge, so that a corrected training shape can pass through
// every annotated point (Candide-3 has 3 brow vertices for a markup's 5 brow points and 7 jaw vertices for
// 13 jaw points; between two vertices a straight edge cannot follow the curve).
// Each added vertex is defined along one Candide edge, p = (1 - t) * v[a] + t * v[b], so its 3D position,
// depth, shape and animation units follow from the two ends and the first 113 vertices keep their FDP
// meaning; the added vertices come after Candide's own (ids base_vertex_count and up). A triangle holding a
// split edge is bisected there (its orientation kept). A landmark within `snap_fraction` of an edge end that
// no other landmark uses is moved onto that end instead of splitting a sliver off the triangle.
// The refined scheme names every landmark by one vertex, so a correction can meet it exactly.
#pragma once

#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

namespace facedrive::candide
{

// An added vertex: (1 - t) * vertex a + t * vertex b, a and b Candide vertices, 0 < t < 1.
struct EdgeVertex
{
    int a = 0;
    int b = 0;
    float t = 0.5f;
};

struct RefinedMeshOptions
{
    float snap_fraction = 0.15f;  // a landmark this close (edge fraction) to an unused end moves onto it
    float merge_fraction = 0.04f; // two landmarks this close on one edge share a vertex
};

struct RefinedMesh
{
    int base_vertex_count = 0;                 // Candide-3's: 113
    std::vector<EdgeVertex> added;             // vertex base_vertex_count + i
    std::vector<std::array<int, 3>> triangles; // all of Candide's triangles, split
    std::vector<std::array<int, 3>> checked;   // the checked (frontal) ones, split
    LandmarkScheme scheme;                     // every mapped landmark on one vertex of this mesh

    [[nodiscard]] int vertex_count() const noexcept
    {
        return base_vertex_count + static_cast<int>(added.size());
    }
    // A Candide shape (2 x base or 3 x base columns) with the added vertices appended.
    [[nodiscard]] Eigen::Matrix2Xf extend(const Eigen::Matrix2Xf& base_shape) const;
};

// Refines a mesh of `base_vertex_count` vertices (`triangles`: all of them; `checked`: the subset whose
// orientation a warp needs) for `scheme`'s edge landmarks. Throws Error when a triangle or landmark names a
// vertex out of range.
[[nodiscard]] RefinedMesh refine_for_scheme(int base_vertex_count,
                                            std::span<const std::array<int, 3>> triangles,
                                            std::span<const std::array<int, 3>> checked,
                                            const LandmarkScheme& scheme,
                                            const RefinedMeshOptions& options = {});

// The AAM mesh for `scheme`: refine_for_scheme's when the scheme asks for refinement
// (LandmarkScheme::refine_aam_mesh), else the base mesh itself (no added vertices, the scheme as it is).
[[nodiscard]] RefinedMesh mesh_for_scheme(int base_vertex_count,
                                          std::span<const std::array<int, 3>> triangles,
                                          std::span<const std::array<int, 3>> checked,
                                          const LandmarkScheme& scheme);

// The added vertices appended to a base shape (2 x base or more columns; extra columns are ignored).
[[nodiscard]] Eigen::Matrix2Xf extend_shape(const Eigen::Matrix2Xf& base_shape, int base_vertex_count,
                                            std::span<const EdgeVertex> added);
// The same into `out` (resized only when its size differs, so per-frame use allocates nothing).
void extend_shape_into(const Eigen::Matrix2Xf& base_shape, int base_vertex_count,
                       std::span<const EdgeVertex> added, Eigen::Matrix2Xf& out);

// Candide-3 with the added vertices appended: their neutral position and their rows in every shape and
// animation unit interpolated along their edge (so a fit of the refined model moves them with the surface).
// The triangles stay Candide's.
[[nodiscard]] Model extend_model(const Model& model, std::span<const EdgeVertex> added);

} // namespace facedrive::candide
