// Summary statistics of a FAP sequence for reports such as `facedrive fap-info`.
#include "mpeg4/fap_summary.hpp"

#include <algorithm>
#include <array>

namespace facedrive::mpeg4
{
namespace
{
// Counts the selections that have weight in a frame (each index once per frame).
void count_selections(std::map<int, std::size_t>& counts, int first, bool first_counts, int second,
                      bool second_counts)
{
    if (first_counts)
    {
        ++counts[first];
    }
    if (second_counts && !(first_counts && second == first))
    {
        ++counts[second];
    }
}
} // namespace

FapSequenceSummary summarize_fap_sequence(const FapSequence& sequence)
{
    FapSequenceSummary summary;
    summary.frame_count = sequence.frames.size();
    summary.frame_rate = sequence.frame_rate;
    summary.duration_s =
        sequence.frame_rate > 0 ? static_cast<double>(summary.frame_count) / sequence.frame_rate : 0;
    if (!sequence.frames.empty())
    {
        summary.first_frame_number = sequence.frames.front().frame_number;
        summary.last_frame_number = sequence.frames.back().frame_number;
    }
    std::array<FapUsage, fap_count> usage{};
    for (const FapFrame& frame : sequence.frames)
    {
        for (std::size_t i = 2; i < static_cast<std::size_t>(fap_count); ++i)
        {
            if (!frame.mask.test(i))
            {
                continue;
            }
            FapUsage& u = usage[i];
            const double value = frame.values[i];
            u.min_fapu = u.frames_sent == 0 ? value : std::min(u.min_fapu, value);
            u.max_fapu = u.frames_sent == 0 ? value : std::max(u.max_fapu, value);
            ++u.frames_sent;
        }
        if (frame.mask.test(0))
        {
            ++summary.viseme_frames;
            const auto& v = frame.viseme;
            // viseme1 * blend/63 + viseme2 * (1 - blend/63) (section 1.3).
            count_selections(summary.visemes, v.select1, v.blend > 0, v.select2, v.blend < 63);
            summary.max_viseme_blend = std::max(summary.max_viseme_blend, v.blend);
        }
        if (frame.mask.test(1))
        {
            ++summary.expression_frames;
            const auto& e = frame.expression;
            // expression1 * intensity1/63 + expression2 * intensity2/63 (section 1.4).
            count_selections(summary.expressions, e.select1, e.intensity1 > 0, e.select2, e.intensity2 > 0);
            summary.max_expression_intensity =
                std::max({summary.max_expression_intensity, e.intensity1, e.intensity2});
        }
    }
    for (std::size_t i = 2; i < static_cast<std::size_t>(fap_count); ++i)
    {
        if (usage[i].frames_sent > 0)
        {
            usage[i].id = FapId{static_cast<int>(i) + 1};
            summary.low_level.push_back(usage[i]);
        }
    }
    return summary;
}

} // namespace facedrive::mpeg4
