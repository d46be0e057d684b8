// Synthetic animatable face models for tests and benchmarks: a closed UV-sphere "head" of about the
// requested vertex count with smooth local bump targets (one per FAP), plausible FAPUs and FDPs, two eye
// rigs, a few visemes/expressions and a tiny embedded PNG texture. Deterministic for a given seed. Not a
// face: it exercises the file format, the blender and the player without the anatomy module.
#pragma once

#include "afm/face_model.hpp"

#include <cstdint>
#include <vector>

namespace facedrive::afm
{

struct SyntheticModelOptions
{
    int rings = 16;    // latitude rings (vertices ~ rings * segments)
    int segments = 24; // longitude segments
    std::vector<int> faps = {3, 4, 5, 12, 13, 19, 20, 31, 32, 33, 34, 53, 54, 59, 60};
    std::vector<int> negative_faps = {5, 59}; // these also get a target for negative values
    double reference_value = 512.0;           // every target's FAP reference value (negated for those)
    float bump_radius = 0.35f;                // target influence radius (sphere radius 1)
    bool with_texture = true;
    bool with_normal_deltas = true;
    std::uint32_t seed = 1;
};

[[nodiscard]] FaceModel make_synthetic_face_model(const SyntheticModelOptions& options = {});

} // namespace facedrive::afm
