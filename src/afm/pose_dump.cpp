#include "afm/pose_dump.hpp"

#include "afm/blend.hpp"
#include "core/atomic_output.hpp"

#include <nlohmann/json.hpp>
#include <ostream>

namespace facedrive::afm
{
namespace
{
nlohmann::json quaternion_json(const Eigen::Quaternionf& q)
{
    return {q.x(), q.y(), q.z(), q.w()};
}
} // namespace

void write_poses_jsonl(const std::filesystem::path& path, const FaceModel& model,
                       const mpeg4::FapSequence& sequence)
{
    write_file_atomically(path,
                          [&](std::ostream& out)
                          {
                              FapBlender blender(model);
                              FramePose pose;
                              for (std::size_t k = 0; k < sequence.frames.size(); ++k)
                              {
                                  blender.pose(sequence.frames[k], pose);
                                  const nlohmann::json line = {
                                      {"frame", k},
                                      {"frame_number", sequence.frames[k].frame_number},
                                      {"weights", pose.weights},
                                      {"head_rotation", quaternion_json(pose.head_rotation)},
                                      {"left_eye_rotation", quaternion_json(pose.left_eye_rotation)},
                                      {"right_eye_rotation", quaternion_json(pose.right_eye_rotation)}};
                                  out << line.dump() << '\n';
                              }
                          });
}

} // namespace facedrive::afm
