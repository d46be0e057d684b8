// The left half of the player's side-by-side view: the source video with the tracked Candide-3 wireframe
// drawn on each frame, read from the tracker's JSONL point file (docs/track-jsonl.md). Frames are matched
// by time (video frame = round(t * video fps)), so a FAP stream and its source video stay synchronous.
// The triangles are passed in (from the candide module) so render does not depend on candide.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace facedrive::render
{

class TrackedVideoPanel
{
public:
    // Throws Error naming the file when the video cannot be opened or a JSONL line is malformed.
    TrackedVideoPanel(const std::filesystem::path& video, const std::filesystem::path& points_jsonl,
                      std::vector<std::array<int, 3>> triangles);
    ~TrackedVideoPanel();
    TrackedVideoPanel(TrackedVideoPanel&&) noexcept;
    TrackedVideoPanel& operator=(TrackedVideoPanel&&) noexcept;

    // The frame at time t (seconds; times must not decrease between calls) with its wireframe and status;
    // after the video's end, its last frame.
    [[nodiscard]] cv::Mat frame_at(double time_s);
    [[nodiscard]] double frame_rate() const noexcept;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace facedrive::render
