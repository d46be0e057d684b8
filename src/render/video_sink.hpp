// Writing rendered frames to a video file (MP4/H.264 or MPEG-4 Part 2 through OpenCV's VideoWriter and its
// FFmpeg backend). The file is written under a temporary name and renamed on finish(), so a crash or an
// exception never leaves a partial video under the target name.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace facedrive::render
{

struct VideoSinkOptions
{
    double frames_per_second = 25.0;
    // FourCC codes tried in order until one opens ("avc1" H.264 when FFmpeg has an encoder, "mp4v").
    std::vector<std::string> codecs = {"avc1", "mp4v"};
};

class VideoSink
{
public:
    // Frame size is fixed at construction. Throws Error naming the file when no codec opens.
    VideoSink(const std::filesystem::path& path, cv::Size frame_size, const VideoSinkOptions& options = {});
    ~VideoSink(); // without finish(): the temporary file is removed
    VideoSink(const VideoSink&) = delete;
    VideoSink& operator=(const VideoSink&) = delete;

    // CV_8UC3 BGR of the constructor's size; throws Error on a size/type mismatch.
    void write(const cv::Mat& frame_bgr);
    // Closes the stream and renames the file onto the target. Throws Error if no frame was written.
    void finish();

    [[nodiscard]] std::size_t frames_written() const noexcept { return frames_; }
    [[nodiscard]] const std::string& codec() const noexcept { return codec_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::size_t frames_ = 0;
    std::string codec_;
};

} // namespace facedrive::render
