// Project-Out Inverse Compositional AAM fitting (Matthews & Baker 2004, "Active Appearance Models
// Revisited", sections 4.1-4.3): per iteration the image is gather-warped onto s0 (bilinear), the residual
// against A0 (photometrically normalised) gives dp = R * residual in one matrix-vector product, the
// incremental warp is inverted and composed with the current one by the vertex-based approximation (each
// mesh vertex of s0 - dW mapped through the current piecewise-affine warp of every triangle that holds it,
// averaged), and the result is projected back onto the orthonormal similarity + shape bases. Coarse to fine
// over the model's pyramid levels; stops when the shape moves less than a threshold or at an iteration cap.
// FitOptions::algorithm may replace the fixed update matrix by the simultaneous algorithm's increment
// (aam/simultaneous_update.hpp); warping, composition and the pyramid schedule stay the same.
//
// Only the face region of the octaves a fit samples is computed (aam/image_pyramid.hpp build_region).
//
// Usage: PoicFitter fitter(model); FitResult r = fitter.fit(gray_f32, fitter.start_from_box(box));
// then next frame fitter.fit(gray_f32, r.shape, options, r). A fitter owns its Workspace and the
// `FitResult&` forms reuse the result's buffers, so a frame allocates nothing once the first frame at that
// image size has sized them (tests/aam/poic_fitter_test.cpp counts); the forms returning a FitResult
// allocate it. Not thread-safe: one fitter per thread.
#pragma once

#include "aam/image_pyramid.hpp"
#include "aam/model.hpp"
#include "aam/shape_constraint_3d.hpp"

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace facedrive::aam
{

// The warp parameters in level-0 terms: shape = pose(s0 + S p), s0 and S of model.levels[0].shape,
// pose mapping level-0 frame coordinates to image pixels.
struct FitParams
{
    Similarity pose;
    Eigen::VectorXf shape; // p, one per level-0 shape mode (may be empty = all zero)
};

// How an iteration computes its increment: POIC's fixed update matrix (the default, Matthews & Baker), or the
// simultaneous algorithm's project-out Gauss-Newton step with the appearance-dependent Jacobian
// (aam/simultaneous_update.hpp; Tzimiropoulos & Pantic 2013).
enum class FitAlgorithm
{
    ProjectOut,
    Simultaneous,
};

struct FitOptions
{
    FitAlgorithm algorithm = FitAlgorithm::ProjectOut;
    float huber = 0; // Simultaneous only: Huber weighting at this many robust sd (0: least squares)
    // Iteration caps, coarsest level first; missing entries use the last one. {10, 5} = 10 at the coarse
    // level, 5 at the fine one (TRACKING.md section 4.8).
    std::vector<int> max_iterations = {10, 5};
    float min_shape_change_px = 0.1f; // RMS vertex motion (image pixels) that ends a level's iterations
    float clamp_sigmas = 3.0f;        // shape parameters limited to +- this many sd (0: no limit)
    int coarsest_level = -1;          // -1: the model's coarsest; fit levels coarsest_level .. 0
    // The quality's residual weights each pixel by how much its triangle faces the camera
    // (triangle_visibility): a turned head's foreshortened far side, which a frontal appearance model
    // cannot explain, does not read as a bad fit. false: every pixel counts the same.
    bool visible_quality = true;
};

enum class FitStatus
{
    Converged,     // the finest level stopped on a small shape change
    MaxIterations, // the finest level hit its iteration cap (the shape is still usable)
    Diverged,      // numerical failure or a degenerate shape (scale collapsed/exploded, face left the image)
};

struct FitQuality
{
    // RMS of the normalised residual with the appearance subspace projected out, in units of the
    // image's own grey-level sd over the face (0 = perfect, about 1.4 for an unrelated patch), each
    // pixel weighted by its triangle's visibility (FitOptions::visible_quality).
    float residual = 0;
    float shape_sigma_max = 0; // max_i |p_i| / sd_i over the shape parameters
    // 0..1, higher is better: exp(-(residual / 0.5)^2) times exp(-(shape_sigma_max - 3)) beyond 3 sd.
    float score = 0;
};

struct FitResult
{
    FitStatus status = FitStatus::Diverged;
    Eigen::Matrix2Xf shape; // 2 x N image pixels (all model vertices, e.g. the 113 of Candide-3)
    FitParams params;
    FitQuality quality;
    int iterations = 0; // over all levels
};

class PoicFitter
{
public:
    // Keeps a reference: `model` must outlive the fitter.
    explicit PoicFitter(const AamModel& model);
    ~PoicFitter();
    PoicFitter(PoicFitter&&) noexcept;
    PoicFitter& operator=(PoicFitter&&) noexcept;

    // `image` grey, CV_32FC1 or CV_8UC1 (any grey scale: gain and offset are normalised away).
    [[nodiscard]] FitResult fit(const cv::Mat& image, const FitParams& start, const FitOptions& options = {});
    [[nodiscard]] FitResult fit(const cv::Mat& image, const Eigen::Matrix2Xf& start_shape,
                                const FitOptions& options = {});
    // The same into `out` (whose shape and parameter buffers are reused). `start_shape` may be out.shape.
    void fit(const cv::Mat& image, const FitParams& start, const FitOptions& options, FitResult& out);
    void fit(const cv::Mat& image, const Eigen::Matrix2Xf& start_shape, const FitOptions& options,
             FitResult& out);

    // Initial parameters for a Viola-Jones box through the model's box-to-shape relation.
    [[nodiscard]] FitParams start_from_box(const cv::Rect& face_box) const;
    // shape = pose(s0 + S p) at level 0, and its inverse (projection onto the bases).
    [[nodiscard]] Eigen::Matrix2Xf shape_for(const FitParams& params) const;
    [[nodiscard]] FitParams params_for(const Eigen::Matrix2Xf& shape) const;

    [[nodiscard]] const AamModel& model() const { return *model_; }

    // The 2D+3D constraint (shape_constraint_3d.hpp) applied after every update, or none (nullptr, the
    // default). Keeps the pointer: the constraint must outlive the fitter or be reset.
    void set_shape_constraint(Shape3dConstraint* constraint) noexcept { constraint_ = constraint; }

private:
    struct Workspace;
    void shape_into(const FitParams& params, Eigen::Matrix2Xf& out) const;
    void params_into(const Eigen::Matrix2Xf& shape, FitParams& out) const;
    const AamModel* model_;
    Shape3dConstraint* constraint_ = nullptr;
    std::unique_ptr<Workspace> work_;
};

} // namespace facedrive::aam
