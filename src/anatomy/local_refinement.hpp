// Local refinement of the simulated skin where a coarse mesh would make the lips and eyelids too stiff to
// move (ANATOMY.md: they need several springs across their height). Skin triangles within a radius of the
// listed feature points that are larger than a size (the edge of the equilateral triangle of the same
// area) are split 1:4 at their edge midpoints, and their neighbours are split so that the mesh stays
// conforming (red-green refinement), for a few rounds. Edges are matched by position, so UV seams stay
// closed. The original vertices keep their indices and positions; new vertices are appended and belong to
// the skin, so the tissue is simulated at the finer resolution and the targets are read back at the
// original vertices.
#pragma once

#include "anatomy/anatomy_config.hpp"
#include "anatomy/anatomy_input.hpp"

#include <string>
#include <vector>

namespace facedrive::anatomy
{

struct RefinementReport
{
    int rounds = 0; // rounds that split something
    std::size_t added_vertices = 0;
    std::size_t split_triangles = 0; // triangles split 1:4 (all rounds)
};

// `es0`: the head's pupil distance in model units.
[[nodiscard]] AnatomyInput refine_locally(const AnatomyInput& input, const RefinementSpec& spec, double es0,
                                          RefinementReport* report = nullptr);

} // namespace facedrive::anatomy
