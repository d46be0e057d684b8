// The 52 ARKit shapes as morph targets of a facedrive head (`build-head --arkit`): shape k is what the
// FAP player (afm::FapBlender: FAP targets by sign, inner/outer lip fill-in, eyeball rigs) shows for the
// FAP values of ARKit shape k at weight 1 in data/interop/arkit_faps.json, minus the neutral. So an ARKit
// weight w on the new target moves the head as the FAP stream of that weight would (exactly for morph
// targets; to first order for the eyeball rotations of the eyeLook shapes, which become linear morphs).
#pragma once

#include "afm/face_model.hpp"
#include "interop/arkit_retarget.hpp"

#include <string>
#include <vector>

namespace facedrive::interop
{

struct ArkitTargetsReport
{
    std::vector<std::string> empty_shapes; // shapes none of whose FAPs the head can show (all-zero target)
    std::vector<int> missing_faps;         // FAPs the table asks for that the head has no target or rig for
};

// Replaces the model's named targets with the 52 ARKit shapes (Apple spelling, arkit_shape_names order).
ArkitTargetsReport add_arkit_targets(afm::FaceModel& model, const ArkitRetarget& retarget);

} // namespace facedrive::interop
