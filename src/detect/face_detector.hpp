// Viola-Jones face detection (Viola & Jones 2001, OpenCV's cascade classifier with the frontal-face
// cascades shipped by Debian's opencv-data). Boxes are in image pixels, largest first.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace facedrive::detect
{

struct FaceDetectOptions
{
    int min_face_px = 40;                  // smallest box side searched
    int max_face_px = 0;                   // largest box side searched (0: no limit)
    double scale_step = 1.1;               // pyramid factor between scanned window sizes
    int min_neighbors = 3;                 // overlapping raw detections needed to accept a box
    std::optional<cv::Rect> search_region; // only look inside this rectangle (clipped to the image)
};

// The cascade file used when none is given: haarcascade_frontalface_alt2.xml from opencv-data (falls back
// to haarcascade_frontalface_default.xml). Not checked for existence.
[[nodiscard]] std::filesystem::path default_cascade_path();

class FaceDetector
{
public:
    // Loads the cascade; throws Error naming the file (and the Debian package) if it is missing or invalid.
    explicit FaceDetector(const std::filesystem::path& cascade = default_cascade_path());
    ~FaceDetector();
    FaceDetector(FaceDetector&&) noexcept;
    FaceDetector& operator=(FaceDetector&&) noexcept;

    // Faces in an 8-bit grey image (CV_8UC1), largest first; empty if none. Not thread-safe (OpenCV's
    // cascade keeps scratch state): use one detector per thread.
    [[nodiscard]] std::vector<cv::Rect> detect(const cv::Mat& gray_u8) const;
    [[nodiscard]] std::vector<cv::Rect> detect(const cv::Mat& gray_u8,
                                               const FaceDetectOptions& options) const;

    // Re-detection near a previous box: searches the box grown by `margin` times its size on each side,
    // for faces between half and twice its size. Largest first.
    [[nodiscard]] std::vector<cv::Rect> detect_near(const cv::Mat& gray_u8, const cv::Rect& last_box,
                                                    double margin = 0.5) const;

    [[nodiscard]] const std::filesystem::path& cascade_path() const noexcept { return path_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::filesystem::path path_;
};

} // namespace facedrive::detect
