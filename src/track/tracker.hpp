// The tracking state machine (Searching -> Tracking -> Lost -> ...): the first frame starts from a
// Viola-Jones detection and the fitter's box-to-shape initialisation; each next frame starts from the
// previous fit; when the fit's quality (or a size/position sanity check) says the face is lost, it
// re-detects near the last position first, then in the whole frame (TRACKING.md 4.7; OpenFace #273),
// and while lost it also fits from the last accepted shape (a turned head the detector does not find).
// Frames without an accepted fit are reported Lost and carry no shape.
#pragma once

#include <Eigen/Core>
#include <concepts>
#include <opencv2/core.hpp>
#include <optional>
#include <string_view>
#include <vector>

namespace facedrive::track
{

enum class TrackState
{
    Searching, // no face yet
    Tracking,  // the last frame gave a good fit
    Lost       // the last frame gave none; re-detecting
};

enum class FrameStatus
{
    Tracked,    // fitted from the previous frame's shape (or, while lost, from the last accepted one)
    Redetected, // fitted from a fresh detection (also the first frame and every still image)
    Lost        // no acceptable fit: no shape
};

[[nodiscard]] std::string_view to_string(FrameStatus status);

// What one fit gave: `quality` in [0, 1] (1 = perfect), `converged` false when the fitter diverged.
struct FitOutcome
{
    bool converged = false;
    double quality = 0;
    Eigen::Matrix2Xf shape; // 2 x vertices, image pixels
    int iterations = 0;
};

// The fitter the tracker drives (the AAM POIC fitter through a thin adapter; fakes in tests). Called
// once or a few times per frame, so this is a compile-time interface, not a virtual one. The outcome is
// written into `out`, whose shape buffer the tracker recycles (no allocation per tracked frame).
template <class F>
concept ShapeFitter = requires(F& fitter, const cv::Mat& gray_f32, const Eigen::Matrix2Xf& start,
                               const cv::Rect& box, FitOutcome& out)
{
    {
        fitter.fit_from_shape(gray_f32, start, out)
        } -> std::same_as<void>;
    {
        fitter.fit_from_box(gray_f32, box, out)
        } -> std::same_as<void>;
};

// A face detector (detect::FaceDetector or a fake): boxes largest first.
template <class D>
concept FaceFinder = requires(const D& detector, const cv::Mat& gray_u8, const cv::Rect& last, double margin)
{
    {
        detector.detect(gray_u8)
        } -> std::convertible_to<std::vector<cv::Rect>>;
    {
        detector.detect_near(gray_u8, last, margin)
        } -> std::convertible_to<std::vector<cv::Rect>>;
};

struct TrackerOptions
{
    double min_quality = 0.5;    // fits below this are lost (the fitter's quality scale, 0..1)
    double near_margin = 0.5;    // re-detection region: the last face box grown by this times its size
    int boxes_tried = 2;         // detections fitted per search, largest first
    int redetect_every = 0;      // also restart from detection every N tracked frames (0: never)
    double min_face_px = 16;     // a shape narrower than this is lost
    double max_face_ratio = 1.5; // ... or wider than this times the image width
    // While lost, when no detection gives a fit, also fit from the last accepted shape (a turned head
    // that the frontal detector misses is found again from its last turned fit).
    bool resume_from_last = true;
};

struct TrackedFrame
{
    FrameStatus status = FrameStatus::Lost;
    double quality = 0;                // of the accepted fit, or of the best rejected attempt when lost
    Eigen::Matrix2Xf shape;            // 2 x vertices in image pixels; empty when lost
    int iterations = 0;                // fitter iterations summed over all attempts this frame
    std::optional<cv::Rect> detection; // the box the shape came from when redetected
};

// The bounding box of a shape (rounded outwards).
[[nodiscard]] cv::Rect shape_bounds(const Eigen::Matrix2Xf& shape);

// True when the shape is a plausible face in an image of this size (see TrackerOptions).
[[nodiscard]] bool plausible_shape(const Eigen::Matrix2Xf& shape, const cv::Size& image,
                                   const TrackerOptions& options);

} // namespace facedrive::track

#include "track/detail/tracker_impl.hpp"
