// Refinement of fitted landmarks by cascaded linear regression on local appearance (issue 15): the
// Supervised Descent Method of Xiong & De la Torre (CVPR 2013, "Supervised descent method and its
// applications to face alignment"), person-specific, trained on the same annotated stills as the AAM.
// The AAM's points are confined to its shape subspace; a held-out expression outside the span of ~15
// training shapes cannot be reached by any AAM fit. Here each landmark moves on its own: stage k maps the
// concatenated descriptors phi(x) of every landmark to an update, x <- x + T^-1 (R_k phi(x) + b_k).
// Descriptors are HOG-like (Dalal & Triggs 2005): a square window around each landmark in the face's
// normalised frame (T: the similarity taking the current landmarks onto the mean shape, scaled to
// face_width_px), 4x4 cells of 8 unsigned-orientation bins, each landmark's 128 values L2-normalised,
// clipped at 0.2 and normalised again (Lowe 2004). Windows shrink from stage to stage (coarse to fine).
// Training: every still gets `starts_per_image` perturbed starts (its own shape blended toward another
// still's by up to `blend_max` in the normalised frame, the expression error an AAM leaves, then jittered
// by a random similarity); each stage is a ridge regression from the descriptors to the remaining
// displacement, solved in its dual form (n starts << descriptor length), and moves the starts on for the
// next stage.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

namespace facedrive::aam
{

struct LandmarkRegressorOptions
{
    int stages = 4;
    float first_window = 0.30f;  // the first stage's window side, fraction of face_width_px
    float last_window = 0.12f;   // the last stage's (geometric steps in between)
    float face_width_px = 96.0f; // the mean shape's width in the normalised frame
    int starts_per_image = 60;
    float blend_max = 0.7f;           // toward another still's shape, uniform in [0, blend_max]
    float translation_sigma = 0.03f;  // jitter, fraction of face_width_px
    float scale_sigma = 0.03f;        // relative
    float rotation_sigma_rad = 0.04f; // in-plane
    float ridge = 0.5f;               // lambda, relative to the mean squared norm of a centred descriptor
    unsigned seed = 15;
};

// One linear stage: update (2 x landmarks, column-major: x0 y0 x1 y1 ...) = R * phi + b.
struct LandmarkRegressorStage
{
    float window_px = 0; // window side in the normalised frame
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> R;
    Eigen::VectorXf b;
};

// Runtime. refine() allocates nothing once the regressor has been used once (its workspace is sized on
// first use); one instance per thread.
class LandmarkRegressor
{
public:
    LandmarkRegressor() = default;
    LandmarkRegressor(std::vector<int> columns, Eigen::Matrix2Xf mean,
                      std::vector<LandmarkRegressorStage> stages);

    [[nodiscard]] bool empty() const noexcept { return stages_.empty(); }
    // Landmark columns the regressor moves (those annotated on every training still); others stay.
    [[nodiscard]] const std::vector<int>& columns() const noexcept { return columns_; }
    [[nodiscard]] const std::vector<LandmarkRegressorStage>& stages() const noexcept { return stages_; }
    // The mean shape of columns() in the normalised frame.
    [[nodiscard]] const Eigen::Matrix2Xf& mean() const noexcept { return mean_; }

    // Moves `landmarks` (2 x K, K > every column used; those columns finite) toward the face in `gray_f32`
    // (CV_32F, one channel). Runs the first `stage_count` stages (all when negative).
    void refine(const cv::Mat& gray_f32, Eigen::Matrix2Xf& landmarks, int stage_count = -1);

    // The descriptor of `points` (2 x columns().size()) for stage `stage` into `out` (sized
    // descriptor_length()); used by training and tests.
    void describe(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& points, float window_px,
                  Eigen::Ref<Eigen::VectorXf> out) const;
    [[nodiscard]] Eigen::Index descriptor_length() const noexcept;

private:
    std::vector<int> columns_;
    Eigen::Matrix2Xf mean_;
    std::vector<LandmarkRegressorStage> stages_;
    Eigen::Matrix2Xf points_, moved_;
    Eigen::VectorXf phi_, update_;
};

// Trains on `images` (CV_32F gray) and their `landmarks` (2 x K each, the same K; NaN where not
// annotated). Throws Error when fewer than 2 images are given, the sizes differ, or fewer than 3 columns
// are annotated on every image.
[[nodiscard]] LandmarkRegressor train_landmark_regressor(std::span<const cv::Mat> images,
                                                         std::span<const Eigen::Matrix2Xf> landmarks,
                                                         const LandmarkRegressorOptions& options = {});

} // namespace facedrive::aam
