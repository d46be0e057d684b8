#include "aam/appearance_model.hpp"

#include "core/error.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace facedrive::aam
{

void normalise_texture(Eigen::Ref<Eigen::VectorXf> texture)
{
    if (texture.size() == 0)
    {
        return;
    }
    const double mean = texture.cast<double>().mean();
    texture.array() -= static_cast<float>(mean);
    const double sd = std::sqrt(texture.cast<double>().squaredNorm() / static_cast<double>(texture.size()));
    if (sd > 1e-12)
    {
        texture /= static_cast<float>(sd);
    }
}

AppearanceModel build_appearance_model(const Eigen::MatrixXf& textures, const AppearanceModelOptions& options)
{
    if (textures.cols() < 2)
    {
        throw Error("an appearance model needs at least 2 training textures, got " +
                    std::to_string(textures.cols()));
    }
    const double samples = static_cast<double>(textures.cols());
    AppearanceModel model;
    Eigen::VectorXf mean = textures.rowwise().mean();
    normalise_texture(mean);
    model.mean = mean;
    const Eigen::MatrixXd x = (textures.colwise() - model.mean).cast<double>();
    const Eigen::MatrixXd gram = x.transpose() * x / samples;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
    const Eigen::VectorXd values = eig.eigenvalues().reverse();
    const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
    const double total = std::max(values.sum(), 1e-30);
    int k = 0;
    double kept = 0;
    while (k < values.size() && k < options.max_modes && values(k) > 1e-9 * total &&
           kept < options.retained_variance * total)
    {
        kept += values(k);
        ++k;
    }
    Eigen::MatrixXd modes = x * vectors.leftCols(k);
    for (int j = 0; j < k; ++j)
    {
        for (int i = 0; i < j; ++i)
        {
            modes.col(j) -= modes.col(i).dot(modes.col(j)) * modes.col(i);
        }
        modes.col(j).normalize();
    }
    model.modes = modes.cast<float>();
    model.variances =
        ((modes.transpose() * x).array().square().rowwise().sum() / samples).cast<float>().matrix();
    model.retained_variance = static_cast<float>(kept / total);
    return model;
}

Eigen::VectorXf project_appearance(const AppearanceModel& model, const Eigen::VectorXf& texture)
{
    return model.modes.transpose() * (texture - model.mean);
}

Eigen::VectorXf reconstruct_appearance(const AppearanceModel& model, const Eigen::VectorXf& params)
{
    return model.mean + model.modes.leftCols(params.size()) * params;
}

} // namespace facedrive::aam
