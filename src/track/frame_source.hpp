// Frame sources for the tracker: a video file, a single image, a folder of images (each fitted on its own
// from detection) or a live camera ("camera:N", OpenCV VideoCapture). Every frame is decoded once into
// reused buffers: the colour image (for overlays), 8-bit grey (for Viola-Jones) and float32 grey in
// [0, 255] (for the AAM fitter).
#pragma once

#include <cstddef>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::track
{

enum class SourceKind
{
    Video,
    Image,
    ImageFolder,
    Camera
};

struct Frame
{
    int index = 0;                     // 0-based position in the source
    std::optional<std::string> source; // image file name for stills, nullopt for video and camera
    std::optional<double> time_s;      // presentation time; nullopt for stills
    cv::Mat bgr;                       // CV_8UC3 as decoded
    cv::Mat gray_u8;                   // CV_8UC1
    cv::Mat gray_f32;                  // CV_32FC1, same values as gray_u8
};

class FrameSource
{
public:
    // SRC: "camera:N", a folder (its images in name order), an image file or a video file. Throws Error
    // naming SRC when it cannot be opened or a folder holds no images.
    explicit FrameSource(const std::string& spec);

    [[nodiscard]] SourceKind kind() const noexcept { return kind_; }
    // True when frames are unrelated stills: each is fitted from detection, never from the previous one.
    [[nodiscard]] bool independent_frames() const noexcept
    {
        return kind_ == SourceKind::Image || kind_ == SourceKind::ImageFolder;
    }
    // Frames per second of a video or camera (25 when the container does not say); 0 for stills.
    [[nodiscard]] double frame_rate() const noexcept { return frame_rate_; }
    // Frames expected (0 when unknown, e.g. a camera); a container's count may be approximate.
    [[nodiscard]] std::size_t frame_count_hint() const noexcept { return count_hint_; }
    [[nodiscard]] const std::string& spec() const noexcept { return spec_; }

    // Decodes the next frame into `frame` (reusing its buffers); false at the end. Throws Error when a
    // folder's image cannot be read.
    bool next(Frame& frame);

    // A damaged video, seen so far: frames missing between decoded ones (gaps of more than 1.5 frame
    // intervals in the decoder's timestamps: packets it could not decode, or dropped), and, once next()
    // has returned false, whether the stream ended well before the frame count its container announced
    // (a truncated or corrupt file). Always 0 / false for stills and cameras.
    [[nodiscard]] std::size_t missing_frames() const noexcept { return missing_frames_; }
    [[nodiscard]] bool ended_early() const noexcept { return ended_early_; }

private:
    void convert(Frame& frame) const;
    void note_timestamp_gap();

    std::string spec_;
    SourceKind kind_ = SourceKind::Video;
    cv::VideoCapture capture_;
    std::vector<std::filesystem::path> images_;
    std::size_t next_image_ = 0;
    int next_index_ = 0;
    double frame_rate_ = 0;
    std::size_t count_hint_ = 0;
    double camera_start_s_ = 0;
    double last_position_ms_ = -1;
    std::size_t missing_frames_ = 0;
    bool ended_early_ = false;
};

// True for file names OpenCV reads as still images (by extension: png, jpg, jpeg, bmp, pgm, ppm, tif,
// tiff, webp; case-insensitive).
[[nodiscard]] bool is_image_file(const std::filesystem::path& path);

} // namespace facedrive::track
