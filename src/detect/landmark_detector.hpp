// Automatic 68-point facial landmarks: dlib's shape predictor (ensemble of regression trees, Kazemi &
// Sullivan CVPR 2014) with the iBUG-300W model from Debian's libdlib-data. Points come in iBUG 68 order
// (0-16 jaw, 17-26 brows, 27-35 nose, 36-47 eyes, 48-67 mouth), in image pixels.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>

namespace facedrive::detect
{

// /usr/share/dlib/shape_predictor_68_face_landmarks.dat (libdlib-data). Not checked for existence.
[[nodiscard]] std::filesystem::path default_predictor_path();

class LandmarkDetector
{
public:
    // Loads the model (about 100 MB, ~1 s); throws Error naming the file and the Debian package if it is
    // missing or not a dlib shape predictor.
    explicit LandmarkDetector(const std::filesystem::path& model = default_predictor_path());
    ~LandmarkDetector();
    LandmarkDetector(LandmarkDetector&&) noexcept;
    LandmarkDetector& operator=(LandmarkDetector&&) noexcept;

    // The 68 points (2x68, column i = iBUG point i) for a face box (e.g. from FaceDetector) in an 8-bit
    // grey image. Thread-safe (the predictor is read-only).
    [[nodiscard]] Eigen::Matrix2Xf landmarks(const cv::Mat& gray_u8, const cv::Rect& face) const;

    [[nodiscard]] int point_count() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace facedrive::detect
