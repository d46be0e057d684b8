#include "aam/appearance_model.hpp"

#include "aam/detail/pca.hpp"
#include "core/error.hpp"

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
    AppearanceModel model;
    Eigen::VectorXf mean = textures.rowwise().mean();
    normalise_texture(mean);
    model.mean = mean;
    const Eigen::MatrixXd x = (textures.colwise() - model.mean).cast<double>();
    const detail::PcaModes pca = detail::gram_pca(x, options.retained_variance, options.max_modes);
    model.modes = pca.modes.cast<float>();
    model.variances = pca.variances.cast<float>();
    model.retained_variance = static_cast<float>(pca.retained);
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
