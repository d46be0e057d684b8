// Module afm: the animatable face model (AFM): a neutral head mesh plus one morph target per MPEG-4 FAP,
// each with the FAP value it was synthesised for, the head's FAPUs and FDP positions and the pivot for
// rigid head rotation; its glTF 2.0 reading and writing; and blending a frame of FAP values into vertex
// positions. It knows nothing of how targets are made (anatomy) or shown (render).
#pragma once

#include "head/mesh.hpp"
#include "mpeg4/fap_table.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace facedrive::afm
{

// One morph target: the displacement of every vertex when FAP `fap` has value `reference_value`. A FAP may
// have one target per direction (e.g. the lower lip raised by the orbicularis oris, lowered by the depressor
// labii inferioris): a value uses the target of its own sign, else extrapolates the other one.
struct MorphTarget
{
    int fap = 0;                      // MPEG-4 FAP number, 3..68 (1-based, as the standard numbers them)
    std::string name;                 // FAP name, e.g. "open_jaw"
    double reference_value = 512.0;   // FAP units the displacement corresponds to
    Eigen::Matrix3Xf position_deltas; // 3 x V
    Eigen::Matrix3Xf normal_deltas;   // 3 x V (may be empty)
};

// A morph target that FAP playback does not drive: a named shape for other tools, e.g. the 52 ARKit shapes
// that `build-head --arkit` makes from the FAP targets. Stored after the FAP targets.
struct NamedTarget
{
    std::string name;                 // unique, e.g. "jawOpen"
    Eigen::Matrix3Xf position_deltas; // 3 x V
    Eigen::Matrix3Xf normal_deltas;   // 3 x V (may be empty)
};

// A target's name: the FAP's, with "_neg" when it was made for a negative value (glTF target names must be
// unique, and a FAP may have a target per direction).
[[nodiscard]] inline std::string target_name(int fap, double reference_value)
{
    return std::string(mpeg4::fap_info(mpeg4::FapId{fap}).name) + (reference_value < 0 ? "_neg" : "");
}

// A viseme (FAP 1) or expression (FAP 2) defined as a vector of low-level FAP values (MPEG4_FBA.md 1.3,
// 1.4): at full intensity it shows as if each listed FAP had the given value. Rotation FAPs are allowed.
struct FapCombination
{
    int index = 0;                                  // viseme 0..14 or expression 0..6
    std::string name;                               // "aa", "joy", ...
    std::vector<std::pair<int, double>> fap_values; // (FAP number 3..68, value in FAP units)
};

// An eyeball that FAPs 23-26 rotate rigidly about its centre (empty vertices: the head has none).
struct EyeRig
{
    std::vector<std::uint32_t> vertices; // sorted, unique vertex indices of the eyeball (and iris, pupil)
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();
};

// How much of a hair-strand card (FaceModel::strand_parts) its strands cover, seen from the front: lashes
// are fine hairs about their own width apart, so a lash fringe lets a little over half the light through.
inline constexpr float strand_part_opacity = 0.4f;

// The neutral mesh is in the MPEG-4 face frame (+X the face's left, +Y up, +Z gaze; MPEG4_FBA.md 0), so
// FAP directions apply without a transform and a camera on +Z sees the face.
struct FaceModel
{
    head::Mesh neutral;
    std::vector<MorphTarget> targets;
    std::map<std::string, double> fapu; // "ES0", "IRISD0", "ENS0", "MNS0", "MW0" (model units)
    std::map<std::string, Eigen::Vector3f> fdp_positions; // "2.1" -> neutral position
    Eigen::Vector3f head_pivot = Eigen::Vector3f::Zero(); // rigid head rotation centre (FDP 7.1)

    std::vector<FapCombination> visemes;     // FAP 1 shapes, by index (missing index: neutral)
    std::vector<FapCombination> expressions; // FAP 2 shapes, by index (missing index: neutral)
    EyeRig left_eye;                         // the face's own left (+X)
    EyeRig right_eye;
    std::vector<std::string> hidden_parts; // mesh parts not to draw (e.g. transparent eye-occlusion shells)
    // Mesh parts that are hair-strand cards (eyelashes): the asset maps a strand texture with alpha onto
    // them, which facedrive does not have, so they are drawn translucent (strand_part_opacity, the strands'
    // coverage of the card) instead of as opaque bands.
    std::vector<std::string> strand_parts;
    std::vector<NamedTarget> named_targets; // extra morph targets for other tools (FapBlender ignores them)
    // Encoded image (PNG) the eyeball vertices' UVs map into (render/procedural_eyes.hpp: sclera, iris and
    // pupil for a head without a texture); empty: the eyes use their part colours or the diffuse texture.
    std::vector<std::uint8_t> eye_texture;

    // The index of the target that a value of FAP `fap` with the sign of `value` uses (its own direction's,
    // else the other direction's), or -1.
    [[nodiscard]] int find_target(int fap, double value = 1.0) const noexcept
    {
        int any = -1;
        for (std::size_t i = 0; i < targets.size(); ++i)
        {
            if (targets[i].fap == fap)
            {
                if ((targets[i].reference_value < 0) == (value < 0))
                {
                    return static_cast<int>(i);
                }
                any = static_cast<int>(i);
            }
        }
        return any;
    }
};

} // namespace facedrive::afm
