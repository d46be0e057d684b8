#include "aam/shape_completion.hpp"

#include "aam/similarity.hpp"
#include "core/error.hpp"

#include <Eigen/QR>
#include <string>

namespace facedrive::aam
{
namespace
{

constexpr int completion_rounds = 4;

} // namespace

ShapeCompletion::ShapeCompletion(const ShapeModel& shape, int given) : shape_(&shape)
{
    if (given < 3 || given > shape.vertex_count())
    {
        throw Error("shape completion: " + std::to_string(given) + " given vertices for a model of " +
                    std::to_string(shape.vertex_count()));
    }
    mean_given_ = shape.mean.leftCols(given);
    rows_ = shape.modes.topRows(2 * static_cast<Eigen::Index>(given));
    // The modes are orthonormal over all vertices, not over the given ones: solve least squares.
    solve_ = rows_.completeOrthogonalDecomposition().pseudoInverse();
    local_.resize(2, given);
    params_.resize(shape.mode_count());
    flat_.resize(shape.mean.size());
}

void ShapeCompletion::complete(const Eigen::Matrix2Xf& partial, Eigen::Matrix2Xf& full)
{
    if (partial.cols() != mean_given_.cols())
    {
        throw Error("shape completion: a shape of " + std::to_string(partial.cols()) + " points, expected " +
                    std::to_string(mean_given_.cols()));
    }
    // Alternate the similarity (aligning the current model shape to the given vertices) and the shape
    // parameters (least squares in the model frame): the modes need not be orthogonal to the similarities
    // over the given vertices alone.
    Similarity pose = align_similarity(mean_given_, partial);
    for (int round = 0; round < completion_rounds; ++round)
    {
        const Similarity back = pose.inverse();
        const float c = 1 + back.a;
        for (Eigen::Index i = 0; i < partial.cols(); ++i)
        {
            const float x = partial(0, i), y = partial(1, i);
            local_(0, i) = c * x - back.b * y + back.tx - mean_given_(0, i);
            local_(1, i) = back.b * x + c * y + back.ty - mean_given_(1, i);
        }
        params_.noalias() = solve_ * Eigen::Map<const Eigen::VectorXf>(local_.data(), local_.size());
        Eigen::Map<Eigen::VectorXf>(local_.data(), local_.size()).noalias() = rows_ * params_;
        local_ += mean_given_;
        pose = align_similarity(local_, partial);
    }
    flat_.noalias() = shape_->modes * params_;
    full.resize(2, shape_->vertex_count());
    const float pc = 1 + pose.a;
    for (Eigen::Index i = 0; i < full.cols(); ++i)
    {
        const float x = shape_->mean(0, i) + flat_(2 * i), y = shape_->mean(1, i) + flat_(2 * i + 1);
        full(0, i) = pc * x - pose.b * y + pose.tx;
        full(1, i) = pose.b * x + pc * y + pose.ty;
    }
    full.leftCols(partial.cols()) = partial;
}

} // namespace facedrive::aam
