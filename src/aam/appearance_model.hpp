// Grey-level appearance model over the mask-compacted pixels of the reference frame (Matthews & Baker
// 2004, section 2.1.2): every training texture is photometrically normalised (zero mean, unit standard
// deviation), then PCA with a retained-variance threshold gives A0 and orthonormal eigenfaces A_i.
#pragma once

#include <Eigen/Core>

namespace facedrive::aam
{

struct AppearanceModel
{
    Eigen::VectorXf mean;      // A0 over the masked pixels, zero mean and unit standard deviation
    Eigen::MatrixXf modes;     // M x m orthonormal eigenfaces
    Eigen::VectorXf variances; // m, variance of each mode's coefficient over the training textures
    float retained_variance = 0;

    [[nodiscard]] int pixel_count() const { return static_cast<int>(mean.size()); }
    [[nodiscard]] int mode_count() const { return static_cast<int>(modes.cols()); }
};

struct AppearanceModelOptions
{
    double retained_variance = 0.95;
    int max_modes = 40;
};

// Zero mean, unit standard deviation in place (a constant texture becomes all zeros).
void normalise_texture(Eigen::Ref<Eigen::VectorXf> texture);

// PCA of the textures (one column per training image, already normalised). Throws Error if fewer than
// 2 columns.
[[nodiscard]] AppearanceModel build_appearance_model(const Eigen::MatrixXf& textures,
                                                     const AppearanceModelOptions& options);

// The appearance-parameter projection lambda = A^T (t - A0) and its reconstruction A0 + A lambda.
[[nodiscard]] Eigen::VectorXf project_appearance(const AppearanceModel& model,
                                                 const Eigen::VectorXf& texture);
[[nodiscard]] Eigen::VectorXf reconstruct_appearance(const AppearanceModel& model,
                                                     const Eigen::VectorXf& params);

} // namespace facedrive::aam
