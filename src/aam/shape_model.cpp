#include "aam/shape_model.hpp"

#include "aam/detail/pca.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace facedrive::aam
{
namespace
{

Eigen::Map<const Eigen::VectorXf> as_vector(const Eigen::Matrix2Xf& shape)
{
    return {shape.data(), shape.size()};
}

// Centred, unit Frobenius norm.
Eigen::Matrix2Xf normalised(const Eigen::Matrix2Xf& shape)
{
    Eigen::Matrix2Xf centred = shape.colwise() - shape.rowwise().mean();
    const float norm = centred.norm();
    return norm > 0 ? Eigen::Matrix2Xf(centred / norm) : centred;
}

} // namespace

Eigen::Matrix2Xf ShapeModel::instance(const Similarity& pose, const Eigen::VectorXf& params) const
{
    Eigen::Matrix2Xf shape = mean;
    if (params.size() > 0)
    {
        Eigen::Map<Eigen::VectorXf>(shape.data(), shape.size()) += modes.leftCols(params.size()) * params;
    }
    return pose.apply(shape);
}

void ShapeModel::project(const Eigen::Matrix2Xf& shape, Similarity& pose, Eigen::VectorXf& params) const
{
    pose = align_similarity(mean, shape);
    const Eigen::Matrix2Xf local = pose.inverse().apply(shape) - mean;
    params = modes.transpose() * as_vector(local);
}

ShapeModel ShapeModel::scaled(float factor) const
{
    ShapeModel out = *this;
    out.mean *= factor;
    out.variances *= factor * factor;
    return out;
}

Eigen::Matrix<float, Eigen::Dynamic, 4> similarity_basis(const Eigen::Matrix2Xf& mean)
{
    const Eigen::Index n = mean.cols();
    Eigen::MatrixXd q(2 * n, 4);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        q.row(2 * i) << mean(0, i), -mean(1, i), 1, 0;
        q.row(2 * i + 1) << mean(1, i), mean(0, i), 0, 1;
    }
    for (int j = 0; j < 4; ++j)
    {
        for (int k = 0; k < j; ++k)
        {
            q.col(j) -= q.col(k).dot(q.col(j)) * q.col(k);
        }
        q.col(j).normalize();
    }
    return q.cast<float>();
}

std::vector<Eigen::Matrix2Xf> procrustes_align(const std::vector<Eigen::Matrix2Xf>& shapes,
                                               Eigen::Matrix2Xf& mean, int iterations)
{
    std::vector<Eigen::Matrix2Xf> aligned;
    aligned.reserve(shapes.size());
    for (const auto& s : shapes)
    {
        aligned.push_back(normalised(s));
    }
    // Start from the average of the unrotated shapes, so the mean keeps the shapes' average orientation.
    mean = Eigen::Matrix2Xf::Zero(2, aligned.front().cols());
    for (const auto& s : aligned)
    {
        mean += s;
    }
    mean = normalised(mean);
    for (int it = 0; it < iterations; ++it)
    {
        for (auto& s : aligned)
        {
            s = align_similarity(s, mean).apply(s);
        }
        Eigen::Matrix2Xf next = Eigen::Matrix2Xf::Zero(2, mean.cols());
        for (const auto& s : aligned)
        {
            next += s;
        }
        next = normalised(next);
        // Keep the orientation of the starting mean (the mean's rotation is otherwise free).
        next = align_similarity(next, mean).apply(next);
        next = normalised(next);
        const float change = (next - mean).norm();
        mean = next;
        if (change < 1e-7f)
        {
            break;
        }
    }
    for (auto& s : aligned)
    {
        s = align_similarity(s, mean).apply(s);
    }
    return aligned;
}

ShapeModel build_shape_model(const std::vector<Eigen::Matrix2Xf>& shapes, std::vector<Triangle> triangles,
                             const ShapeModelOptions& options)
{
    if (shapes.size() < 2)
    {
        throw Error("a shape model needs at least 2 training shapes, got " + std::to_string(shapes.size()));
    }
    const Eigen::Index n = shapes.front().cols();
    for (const auto& s : shapes)
    {
        if (s.cols() != n || !s.allFinite())
        {
            throw Error("training shapes must all have " + std::to_string(n) + " finite points");
        }
    }
    Eigen::Matrix2Xf unit_mean;
    std::vector<Eigen::Matrix2Xf> aligned = procrustes_align(shapes, unit_mean);
    const float width = unit_mean.row(0).maxCoeff() - unit_mean.row(0).minCoeff();
    const float factor = options.mean_width_px / width;

    ShapeModel model;
    model.mean = unit_mean * factor;
    model.triangles = std::move(triangles);
    model.similarity_basis = similarity_basis(model.mean);

    // Residuals from the mean in the reference frame, with the similarity directions removed.
    const Eigen::MatrixXd q = model.similarity_basis.cast<double>();
    Eigen::MatrixXd x(2 * n, static_cast<Eigen::Index>(shapes.size()));
    for (std::size_t i = 0; i < aligned.size(); ++i)
    {
        const Eigen::Matrix2Xf d = aligned[i] * factor - model.mean;
        Eigen::VectorXd v = as_vector(d).cast<double>();
        v -= q * (q.transpose() * v);
        x.col(static_cast<Eigen::Index>(i)) = v;
    }
    const detail::PcaModes pca = detail::gram_pca(x, options.retained_variance, options.max_modes, q);
    model.modes = pca.modes.cast<float>();
    model.variances = pca.variances.cast<float>();
    model.retained_variance = static_cast<float>(pca.retained);
    return model;
}

} // namespace facedrive::aam
