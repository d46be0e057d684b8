// The poses afm::FapBlender gives each frame of a FAP sequence, written as JSON lines: the reference that
// other players of the same AFM (the web player in web/, through window.facedrive.weightsAt) are compared
// with. Format: docs/web-player.md "Comparing with the C++ player".
#pragma once

#include "afm/face_model.hpp"
#include "mpeg4/fap_frame.hpp"

#include <filesystem>

namespace facedrive::afm
{

// One line per frame, in order: {"frame": index, "frame_number": n, "weights": [one per target],
// "head_rotation": [x, y, z, w], "left_eye_rotation": [...], "right_eye_rotation": [...]}. Atomic; throws
// Error when the file cannot be written.
void write_poses_jsonl(const std::filesystem::path& path, const FaceModel& model,
                       const mpeg4::FapSequence& sequence);

} // namespace facedrive::afm
