// The `track --fap` stream: the tracked sequence encoded frame by frame with the FAP encoder
// (fap_encoder.hpp) at the input frame rate, against the chosen neutral reference: by default ("auto") the
// person's relaxed face estimated from the statistics of all tracked frames (two passes: estimate, then
// encode; lost frames are left out), or the Candide-3 mean shape ("mean", the paper's choice), or a given
// frame. Lost frames hold the previous frame's values (the neutral face before the first good frame) and
// the header comments say which frames those are. docs/fap-encoding.md explains the choice. When the frames
// carry irises (the eye stage), gaze FAPs 23-26 come from the gaze encoder (gaze_encoder.hpp), calibrated
// on the same sequence and fed each frame's head pose from the FAP encoder; closed eyes and lost frames
// hold the last gaze.
#pragma once

#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "mpeg4/fap_frame.hpp"
#include "track/track_outputs.hpp"

#include <string>
#include <vector>

namespace facedrive::track
{

struct FapStreamOptions
{
    std::string neutral = "auto"; // "auto" (or ""), "mean", or a frame number (must not be lost)
    double frame_rate = 25;
    std::string name = "facedrive";
    std::vector<std::string> comments; // extra header comments (e.g. input and model)
    bool gaze = true;                  // FAPs 23-26 from the recorded irises (when there are any)
};

// Throws Error when `neutral` is not "auto", "", "mean" or a frame number (before any work is done).
void check_neutral_option(const std::string& neutral);

// Throws Error when `neutral` is not valid or names a frame that was lost or is not in `frames`.
[[nodiscard]] mpeg4::FapSequence encode_fap_stream(const std::vector<RecordedFrame>& frames,
                                                   const candide::Model& model,
                                                   const candide::FdpMap& fdp_map,
                                                   const FapStreamOptions& options);

// "3-7, 12, 40-44": frame numbers as ranges (sorted input).
[[nodiscard]] std::string frame_ranges(const std::vector<int>& frames);

} // namespace facedrive::track
