// Module afm: the animatable face model (AFM): a neutral head mesh plus one morph target per MPEG-4 FAP,
// each with the FAP value it was synthesised for, the head's FAPUs and FDP positions and the pivot for
// rigid head rotation; its glTF 2.0 reading and writing; and blending a frame of FAP values into vertex
// positions. It knows nothing of how targets are made (anatomy) or shown (render).
#pragma once

#include "head/mesh.hpp"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace facedrive::afm
{

// One morph target: the displacement of every vertex when FAP `fap` has value `reference_value`.
struct MorphTarget
{
    int fap = 0;                      // MPEG-4 FAP number, 3..68 (1-based, as the standard numbers them)
    std::string name;                 // FAP name, e.g. "open_jaw"
    double reference_value = 512.0;   // FAP units the displacement corresponds to
    Eigen::Matrix3Xf position_deltas; // 3 x V
    Eigen::Matrix3Xf normal_deltas;   // 3 x V (may be empty)
};

struct FaceModel
{
    head::Mesh neutral;
    std::vector<MorphTarget> targets;
    std::map<std::string, double> fapu;                   // "ES0", "IRISD0", "ENS0", "MNS0", "MW0" (model units)
    std::map<std::string, Eigen::Vector3f> fdp_positions; // "2.1" -> neutral position
    Eigen::Vector3f head_pivot = Eigen::Vector3f::Zero(); // rigid head rotation centre (FDP 7.1)
};

} // namespace facedrive::afm
