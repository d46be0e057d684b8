// Least-squares fit of Candide-3 (pose, shape units, animation units) to 2D landmarks under weak
// perspective, as Ahlberg fits the model to key points: Levenberg-Marquardt on the image residual plus a
// Gaussian prior on the shape and animation parameters that keeps them plausible (a MAP estimate).
#pragma once

#include "candide/deformation.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/pose.hpp"

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::candide
{

struct FitOptions
{
    // Units left free, by label or name; empty lists select the defaults (all shape units; the action-unit
    // vectors AUV*, not the FAP units, which duplicate them).
    std::vector<std::string> shape_units;
    std::vector<std::string> animation_units;
    // False: no units of that kind are free (the lists above are ignored). Shape parameters are then held
    // at fixed_shape_params (one per model.shape_units; empty means all zero, the mean shape).
    bool fit_shape = true;
    bool fit_animation = true;
    Eigen::VectorXd fixed_shape_params;
    // Prior standard deviations (model units of the unit vectors); smaller = stiffer.
    double shape_prior_sigma = 0.5;
    double animation_prior_sigma = 0.7;
    // Standard deviation of a landmark's position in model units (the face is about 2 units tall, so
    // 0.02 is 1% of its height). Residuals are divided by scale_px, so the balance between data and
    // prior is the same at any image size.
    double landmark_noise = 0.02;
    int max_iterations = 30;
    double tolerance = 1e-7; // relative decrease of the cost that stops the iterations
    // Start pose; when absent, a similarity alignment of the mean shape to the landmarks.
    std::optional<Pose> initial_pose;
};

struct FitResult
{
    Pose pose;
    Eigen::VectorXd shape_params;     // one per model.shape_units (units not fitted stay 0)
    Eigen::VectorXd animation_params; // one per model.animation_units (units not fitted stay 0)
    Eigen::Matrix2Xf shape_2d;        // 2 x 113 image points (pixels)
    Eigen::Matrix3Xf shape_3d;        // 3 x 113 model-frame shape before pose
    double rms_px = 0;                // RMS over the landmarks used (Euclidean per point)
    int landmarks_used = 0;
    int iterations = 0;
};

// Fits to `landmarks` (2 x scheme.landmark_count image points). Landmarks whose column is NaN, or that the
// scheme does not map, are skipped, so any subset works (at least 4 points are needed). Throws Error when
// the column count does not match the scheme or too few points remain.
[[nodiscard]] FitResult fit_to_landmarks(const Model& model, const LandmarkScheme& scheme,
                                         const Eigen::Matrix2Xf& landmarks, const FitOptions& options = {});

// The same with a reusable fitter: the constructor precomputes the bases for the scheme's points, so
// per-frame fits allocate only the result (fit_points: nothing). Not thread-safe (one workspace); use one per
// thread.
class LandmarkFitter
{
public:
    LandmarkFitter(const Model& model, const LandmarkScheme& scheme, const FitOptions& options = {});
    ~LandmarkFitter();
    LandmarkFitter(LandmarkFitter&&) noexcept;
    LandmarkFitter& operator=(LandmarkFitter&&) noexcept;

    [[nodiscard]] FitResult fit(const Eigen::Matrix2Xf& landmarks);
    // The same fit without building a FitResult, for per-iteration use: writes the pose and returns the
    // fitted points' image positions (2 x the scheme's mapped points, in scheme order; valid until the next
    // call). Allocates nothing.
    [[nodiscard]] const Eigen::Matrix2Xd& fit_points(const Eigen::Matrix2Xf& landmarks, Pose& pose);
    [[nodiscard]] const Deformation& deformation() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace facedrive::candide
