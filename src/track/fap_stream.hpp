// The `track --fap` stream: the tracked sequence encoded frame by frame with the FAP encoder
// (fap_encoder.hpp) at the input frame rate, against the chosen neutral reference (the Candide-3 mean
// shape, a given frame, or the most relaxed frame). Lost frames hold the previous frame's values (the
// neutral face before the first good frame) and the header comments say which frames those are.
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
    std::string neutral; // "" (model mean shape), "auto", or a frame number (must not be lost)
    double frame_rate = 25;
    std::string name = "facedrive";
    std::vector<std::string> comments; // extra header comments (e.g. input and model)
};

// Throws Error when `neutral` is not "", "auto" or the number of a frame that was tracked.
[[nodiscard]] mpeg4::FapSequence encode_fap_stream(const std::vector<RecordedFrame>& frames,
                                                   const candide::Model& model,
                                                   const candide::FdpMap& fdp_map,
                                                   const FapStreamOptions& options);

// "3-7, 12, 40-44": frame numbers as ranges (sorted input).
[[nodiscard]] std::string frame_ranges(const std::vector<int>& frames);

} // namespace facedrive::track
