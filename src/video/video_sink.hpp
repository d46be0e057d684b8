// Writing rendered frames to a video file through FFmpeg's libraries (libavformat muxes, libavcodec encodes
// H.264 with libx264 at a chosen preset and constant-quality factor, or MPEG-4 Part 2 where x264 is
// missing; libswscale converts BGR to YUV 4:2:0, BT.601, tagged so). The file is written under a
// temporary name and renamed on finish() only after it reads back with every frame, so a crash, an
// exception or a full disk never leaves a partial video under the target name.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace facedrive::video
{

struct VideoSinkOptions
{
    double frames_per_second = 25.0;
    // FFmpeg encoder names tried in order until one opens: H.264 (browsers play it), then MPEG-4 Part 2.
    std::vector<std::string> codecs = {"libx264", "mpeg4"};
    // libx264's speed/size trade-off ("ultrafast" ... "veryslow") and constant-quality factor (0 lossless,
    // 23 x264's default; lower is better). "superfast" at 23 takes about a third of the processor time of
    // OpenCV's writer (x264's "medium") for a slightly better picture (PSNR against the rendered frames
    // 46.7 dB against 45.4) in a file about 1.9x the size (docs/play-speed.md).
    std::string preset = "superfast";
    double crf = 23.0;
    int threads = 0;              // encoder threads; 0: as many as FFmpeg picks for this machine
    double keyframe_seconds = 2.; // at most this long between key frames (seeking in a browser)
};

class VideoSink
{
public:
    // Frame size is fixed at construction (H.264 and 4:2:0 need even sizes: Error otherwise). Throws Error
    // naming the file when the container is unknown, the folder is not writable or no encoder opens.
    VideoSink(const std::filesystem::path& path, cv::Size frame_size, const VideoSinkOptions& options = {});
    ~VideoSink(); // without finish(): the temporary file is removed
    VideoSink(const VideoSink&) = delete;
    VideoSink& operator=(const VideoSink&) = delete;

    // CV_8UC3 BGR of the constructor's size; throws Error on a size/type mismatch or a failed write.
    void write(const cv::Mat& frame_bgr);
    // Flushes the encoder, closes the file, reads it back (the container must hold frames_written() video
    // frames) and renames it onto the target. Throws Error if no frame was written or the check fails.
    void finish();

    [[nodiscard]] std::size_t frames_written() const noexcept { return frames_; }
    // The encoder that opened, e.g. "libx264 superfast crf 23" or "mpeg4".
    [[nodiscard]] const std::string& codec() const noexcept { return codec_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::size_t frames_ = 0;
    std::string codec_;
};

// The number of video frames (packets of the first video stream) in a video file, read without decoding;
// throws Error naming the file when FFmpeg cannot open it or it has no video stream.
[[nodiscard]] std::size_t count_video_frames(const std::filesystem::path& path);

} // namespace facedrive::video
