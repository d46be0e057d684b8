// A summary of a FAP sequence (what `facedrive fap-info` prints): frame range and rate, which FAPs are
// sent and their value range, and which visemes / expressions FAP 1 and 2 select.
#pragma once

#include "mpeg4/fap_frame.hpp"

#include <cstddef>
#include <map>
#include <vector>

namespace facedrive::mpeg4
{

struct FapUsage
{
    FapId id;
    std::size_t frames_sent = 0;       // frames whose mask sets this FAP
    double min_fapu = 0, max_fapu = 0; // over the frames that send it
};

struct FapSequenceSummary
{
    std::size_t frame_count = 0;
    double frame_rate = 0;
    double duration_s = 0; // frame_count / frame_rate
    int first_frame_number = 0, last_frame_number = 0;
    std::vector<FapUsage> low_level; // FAPs 3..68 sent in at least one frame, in FAP order
    std::size_t viseme_frames = 0, expression_frames = 0; // frames that send FAP 1 / FAP 2
    std::map<int, std::size_t> visemes, expressions;      // index -> frames it has weight in
    int max_viseme_blend = 0, max_expression_intensity = 0;
};

[[nodiscard]] FapSequenceSummary summarize_fap_sequence(const FapSequence& sequence);

} // namespace facedrive::mpeg4
