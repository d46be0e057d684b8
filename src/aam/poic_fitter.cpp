#include "aam/poic_fitter.hpp"

#include "aam/level_sampling.hpp"
#include "aam/simultaneous_update.hpp"
#include "core/error.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace facedrive::aam
{

// Constant per-level data derived from the model plus this level's scratch buffers.
struct LevelState
{
    Eigen::MatrixXf basis;         // 2N x (4 + k) = [Q S]
    std::vector<int> vertex_start; // CSR: triangles used to move vertex i in composition
    std::vector<int> vertex_triangles;
    std::vector<Eigen::Matrix2f> frame_inverse; // per triangle, inverse of [b - a, c - a] in s0
    Eigen::MatrixXf projected_out;              // M x (m + 2) orthonormal basis of span{1, A0, A_i}
    Eigen::VectorXf sd;                         // per shape mode
    // scratch
    Eigen::VectorXf warped, residual, dp, ds, p, projection;
    Eigen::Matrix2Xf composed, local, next;
    std::vector<float> visibility; // per warp-table triangle (the quality's weights)
};

struct PoicFitter::Workspace
{
    std::vector<LevelState> levels;
    std::vector<SimultaneousUpdate> simultaneous; // per level, built on first use
    ImagePyramid pyramid;
    Eigen::Matrix2Xf shape_octave; // current shape in the sampled octave's pixels
    Eigen::Matrix2Xf shape_image;  // current shape in image pixels
    Eigen::Matrix2Xf start_shape;  // fit(FitParams): the start as a shape
    Eigen::Matrix2Xf local;        // shape_into / params_into: the level-0 frame shape
};

namespace
{

LevelState make_level_state(const AamLevel& level)
{
    LevelState s;
    const ShapeModel& shape = level.shape;
    const int n = shape.vertex_count();
    s.basis = combined_basis(shape);
    s.projected_out = projected_out_basis(level.appearance);
    s.sd = shape.variances.cwiseMax(1e-12f).cwiseSqrt();
    // Triangles per vertex; vertices in no triangle borrow those of the nearest vertex that has some.
    std::vector<std::vector<int>> per_vertex(static_cast<std::size_t>(n));
    for (std::size_t t = 0; t < shape.triangles.size(); ++t)
    {
        for (int v : shape.triangles[t])
        {
            per_vertex[static_cast<std::size_t>(v)].push_back(static_cast<int>(t));
        }
    }
    s.vertex_start.push_back(0);
    for (int v = 0; v < n; ++v)
    {
        const std::vector<int>* list = &per_vertex[static_cast<std::size_t>(v)];
        if (list->empty())
        {
            float best = std::numeric_limits<float>::max();
            for (int u = 0; u < n; ++u)
            {
                const float d = (shape.mean.col(u) - shape.mean.col(v)).squaredNorm();
                if (!per_vertex[static_cast<std::size_t>(u)].empty() && d < best)
                {
                    best = d;
                    list = &per_vertex[static_cast<std::size_t>(u)];
                }
            }
        }
        s.vertex_triangles.insert(s.vertex_triangles.end(), list->begin(), list->end());
        s.vertex_start.push_back(static_cast<int>(s.vertex_triangles.size()));
    }
    for (const Triangle& t : shape.triangles)
    {
        Eigen::Matrix2f m;
        m.col(0) = shape.mean.col(t[1]) - shape.mean.col(t[0]);
        m.col(1) = shape.mean.col(t[2]) - shape.mean.col(t[0]);
        const float det = m.determinant();
        s.frame_inverse.push_back(std::abs(det) > 1e-9f ? Eigen::Matrix2f(m.inverse())
                                                        : Eigen::Matrix2f::Zero());
    }
    s.visibility.resize(level.warp.triangles.size());
    const int pixels = level.warp.pixel_count();
    s.warped.resize(pixels);
    s.residual.resize(pixels);
    s.dp.resize(s.basis.cols());
    s.ds.resize(2 * n);
    s.p.resize(shape.mode_count());
    s.projection.resize(s.projected_out.cols());
    s.composed.resize(2, n);
    s.local.resize(2, n);
    s.next.resize(2, n);
    return s;
}

// pose, p = projection of `shape` onto the level's bases (p clamped); writes pose(s0 + S p) into `out`.
void project_onto_model(const ShapeModel& model, LevelState& s, const Eigen::Matrix2Xf& shape,
                        float clamp_sigmas, Similarity& pose, Eigen::Matrix2Xf& out)
{
    pose = align_similarity(model.mean, shape);
    pose.inverse().apply_into(shape, s.local);
    s.local -= model.mean;
    const Eigen::Map<const Eigen::VectorXf> local(s.local.data(), s.local.size());
    s.p.noalias() = model.modes.transpose() * local;
    if (clamp_sigmas > 0)
    {
        s.p = s.p.cwiseMax(-clamp_sigmas * s.sd).cwiseMin(clamp_sigmas * s.sd);
    }
    Eigen::Map<Eigen::VectorXf> flat(s.local.data(), s.local.size());
    flat.noalias() = model.modes * s.p;
    s.local += model.mean;
    pose.apply_into(s.local, out);
}

// Warps and forms the normalised residual (warped - mean) / sd - A0. Returns false for a flat patch.
bool residual_at(const AamLevel& level, LevelState& s, const cv::Mat& image, const Eigen::Matrix2Xf& shape)
{
    const WarpSums sums = warp_image(image, shape, level.warp, s.warped.data());
    const double m = static_cast<double>(level.warp.pixel_count());
    const double mean = sums.sum / m;
    const double var = sums.sum_squares / m - mean * mean;
    if (!(var > 1e-8))
    {
        return false;
    }
    const float inv_sd = static_cast<float>(1.0 / std::sqrt(var));
    s.residual = (s.warped.array() - static_cast<float>(mean)) * inv_sd - level.appearance.mean.array();
    return true;
}

// Vertex-based composition of the current warp with the inverse of the increment ds (Matthews & Baker
// section 4.1.3): vertex i of s0 - ds mapped through the affine warp of each of its triangles, averaged.
void compose_inverse(const ShapeModel& model, const LevelState& s, const Eigen::Matrix2Xf& current,
                     Eigen::Matrix2Xf& out)
{
    const int n = model.vertex_count();
    for (int i = 0; i < n; ++i)
    {
        const Eigen::Vector2f target(model.mean(0, i) - s.ds(2 * i), model.mean(1, i) - s.ds(2 * i + 1));
        Eigen::Vector2f sum = Eigen::Vector2f::Zero();
        const int begin = s.vertex_start[static_cast<std::size_t>(i)];
        const int end = s.vertex_start[static_cast<std::size_t>(i) + 1];
        for (int k = begin; k < end; ++k)
        {
            const int t = s.vertex_triangles[static_cast<std::size_t>(k)];
            const Triangle& tri = model.triangles[static_cast<std::size_t>(t)];
            const Eigen::Vector2f u =
                s.frame_inverse[static_cast<std::size_t>(t)] * (target - model.mean.col(tri[0]));
            const Eigen::Vector2f a = current.col(tri[0]);
            sum += a + u.x() * (current.col(tri[1]) - a) + u.y() * (current.col(tri[2]) - a);
        }
        out.col(i) = end > begin ? Eigen::Vector2f(sum / static_cast<float>(end - begin))
                                 : Eigen::Vector2f(current.col(i));
    }
}

bool plausible(const Eigen::Matrix2Xf& shape, const cv::Size& image_size, float start_scale,
               const Similarity& pose)
{
    if (!shape.allFinite())
    {
        return false;
    }
    const float scale = pose.scale();
    if (!(scale > 0.2f * start_scale && scale < 5.0f * start_scale))
    {
        return false;
    }
    const float cx = shape.row(0).mean();
    const float cy = shape.row(1).mean();
    return cx >= 0 && cy >= 0 && cx < static_cast<float>(image_size.width) &&
           cy < static_cast<float>(image_size.height);
}

} // namespace

PoicFitter::PoicFitter(const AamModel& model) : model_(&model), work_(std::make_unique<Workspace>())
{
    if (model.levels.empty())
    {
        throw Error("PoicFitter: the model has no pyramid levels");
    }
    for (const AamLevel& level : model.levels)
    {
        work_->levels.push_back(make_level_state(level));
    }
    work_->shape_octave.resize(2, model.vertex_count());
    work_->shape_image.resize(2, model.vertex_count());
    work_->start_shape.resize(2, model.vertex_count());
    work_->local.resize(2, model.vertex_count());
}

PoicFitter::~PoicFitter() = default;
PoicFitter::PoicFitter(PoicFitter&&) noexcept = default;
PoicFitter& PoicFitter::operator=(PoicFitter&&) noexcept = default;

FitParams PoicFitter::start_from_box(const cv::Rect& face_box) const
{
    return FitParams{model_->box_to_shape.pose_for_box(face_box),
                     Eigen::VectorXf::Zero(model_->levels.front().shape.mode_count())};
}

void PoicFitter::shape_into(const FitParams& params, Eigen::Matrix2Xf& out) const
{
    const ShapeModel& shape = model_->levels.front().shape;
    Eigen::Matrix2Xf& local = work_->local;
    local = shape.mean;
    const Eigen::Index k = std::min<Eigen::Index>(shape.mode_count(), params.shape.size());
    if (k > 0)
    {
        Eigen::Map<Eigen::VectorXf>(local.data(), local.size()).noalias() +=
            shape.modes.leftCols(k) * params.shape.head(k);
    }
    out.resize(2, local.cols());
    params.pose.apply_into(local, out);
}

void PoicFitter::params_into(const Eigen::Matrix2Xf& shape, FitParams& out) const
{
    const ShapeModel& model = model_->levels.front().shape;
    Eigen::Matrix2Xf& local = work_->local;
    out.pose = align_similarity(model.mean, shape);
    out.pose.inverse().apply_into(shape, local);
    local -= model.mean;
    out.shape.resize(model.mode_count());
    out.shape.noalias() =
        model.modes.transpose() * Eigen::Map<const Eigen::VectorXf>(local.data(), local.size());
}

Eigen::Matrix2Xf PoicFitter::shape_for(const FitParams& params) const
{
    Eigen::Matrix2Xf out;
    shape_into(params, out);
    return out;
}

FitParams PoicFitter::params_for(const Eigen::Matrix2Xf& shape) const
{
    FitParams out;
    params_into(shape, out);
    return out;
}

FitResult PoicFitter::fit(const cv::Mat& image, const FitParams& start, const FitOptions& options)
{
    FitResult out;
    fit(image, start, options, out);
    return out;
}

FitResult PoicFitter::fit(const cv::Mat& image, const Eigen::Matrix2Xf& start_shape,
                          const FitOptions& options)
{
    FitResult out;
    fit(image, start_shape, options, out);
    return out;
}

void PoicFitter::fit(const cv::Mat& image, const FitParams& start, const FitOptions& options, FitResult& out)
{
    shape_into(start, work_->start_shape);
    fit(image, work_->start_shape, options, out);
}

namespace
{

cv::Rect2f bounds(const Eigen::Matrix2Xf& shape)
{
    const Eigen::Vector2f lo = shape.rowwise().minCoeff();
    const Eigen::Vector2f hi = shape.rowwise().maxCoeff();
    return {lo.x(), lo.y(), hi.x() - lo.x(), hi.y() - lo.y()};
}

bool finite(const cv::Rect2f& box)
{
    return std::isfinite(box.x) && std::isfinite(box.y) && std::isfinite(box.width) &&
           std::isfinite(box.height);
}

// Room around the face in the pyramid's region (octave-0 pixels): a quarter of the face for motion
// during the fit plus a few pixels of octave `octave` for its pyrDown edge.
float region_margin_px(const cv::Rect2f& face, int octave)
{
    return 0.25f * std::max(face.width, face.height) +
           static_cast<float>((ImagePyramid::guard_px() + 2) << octave);
}

// Octave `octave` for sampling `shape_octave` (its pixels): the pyramid's region grown first if the
// shape has left the part of it that equals the whole-image pyramid.
const cv::Mat& sampled_octave(ImagePyramid& pyramid, int octave, const Eigen::Matrix2Xf& shape_octave)
{
    const cv::Rect2f box = bounds(shape_octave);
    if (finite(box) && !pyramid.covers(octave, box)) // a shape gone non-finite is plausible()'s to reject
    {
        const float f = std::ldexp(1.0f, octave);
        const cv::Rect2f image_box((box.x + 0.5f) * f - 0.5f, (box.y + 0.5f) * f - 0.5f, box.width * f,
                                   box.height * f);
        pyramid.cover(image_box, region_margin_px(image_box, octave));
    }
    return pyramid.octave(octave);
}

} // namespace

void PoicFitter::fit(const cv::Mat& image, const Eigen::Matrix2Xf& start_shape, const FitOptions& options,
                     FitResult& result)
{
    if (image.empty() || image.channels() != 1)
    {
        throw Error("PoicFitter::fit needs a non-empty single-channel grey image");
    }
    if (start_shape.cols() != model_->vertex_count())
    {
        throw Error("PoicFitter::fit: start shape has " + std::to_string(start_shape.cols()) +
                    " points, the model " + std::to_string(model_->vertex_count()));
    }
    Workspace& w = *work_;
    const int level_count = static_cast<int>(model_->levels.size());
    const int coarsest =
        options.coarsest_level < 0 ? level_count - 1 : std::min(options.coarsest_level, level_count - 1);
    if (options.algorithm == FitAlgorithm::Simultaneous && w.simultaneous.empty())
    {
        for (const AamLevel& level : model_->levels)
        {
            w.simultaneous.emplace_back(level);
        }
    }
    w.shape_image = start_shape;
    const float start_scale = align_similarity(model_->levels.front().shape.mean, start_shape).scale();
    {
        const int octaves = octaves_for_size(image.size());
        const cv::Rect2f face = bounds(start_shape);
        const int first_octave = choose_octave(
            align_similarity(model_->levels[static_cast<std::size_t>(coarsest)].shape.mean, start_shape)
                .scale(),
            octaves);
        const float margin = region_margin_px(face, first_octave);
        w.pyramid.build_region(image, octaves,
                               finite(face)
                                   ? cv::Rect(cv::Point(static_cast<int>(std::floor(face.x - margin)),
                                                        static_cast<int>(std::floor(face.y - margin))),
                                              cv::Point(static_cast<int>(std::ceil(face.br().x + margin)),
                                                        static_cast<int>(std::ceil(face.br().y + margin))))
                                   : cv::Rect(0, 0, image.cols, image.rows));
    }

    result.status = FitStatus::MaxIterations;
    result.quality = FitQuality{};
    result.iterations = 0;
    bool converged_last = false;
    for (int l = coarsest; l >= 0; --l)
    {
        const AamLevel& level = model_->levels[static_cast<std::size_t>(l)];
        LevelState& s = w.levels[static_cast<std::size_t>(l)];
        const std::size_t cap_index = static_cast<std::size_t>(coarsest - l);
        const int cap = options.max_iterations.empty()
                            ? 10
                            : options.max_iterations[std::min(cap_index, options.max_iterations.size() - 1)];
        // Sample from the octave matching this level's frame; work in that octave's pixels.
        const int octave = choose_octave(align_similarity(level.shape.mean, w.shape_image).scale(),
                                         w.pyramid.octave_count());
        const Similarity to_octave = octave_transform(octave);
        const float octave_px = std::ldexp(1.0f, octave);
        to_octave.apply_into(w.shape_image, s.next);
        Similarity pose;
        project_onto_model(level.shape, s, s.next, options.clamp_sigmas, pose, w.shape_octave);
        converged_last = false;
        for (int it = 0; it < cap; ++it)
        {
            ++result.iterations;
            const cv::Mat& octave_image = sampled_octave(w.pyramid, octave, w.shape_octave);
            if (!residual_at(level, s, octave_image, w.shape_octave))
            {
                result.status = FitStatus::Diverged;
                break;
            }
            if (options.algorithm == FitAlgorithm::Simultaneous)
            {
                w.simultaneous[static_cast<std::size_t>(l)].step(s.residual, options.huber, s.dp);
            }
            else
            {
                s.dp.noalias() = level.update * s.residual;
            }
            s.ds.noalias() = s.basis * s.dp;
            compose_inverse(level.shape, s, w.shape_octave, s.composed);
            if (constraint_ != nullptr)
            {
                constraint_->apply(s.composed);
            }
            project_onto_model(level.shape, s, s.composed, options.clamp_sigmas, pose, s.next);
            const float change_px =
                std::sqrt((s.next - w.shape_octave).squaredNorm() / static_cast<float>(s.next.cols())) *
                octave_px;
            w.shape_octave.swap(s.next);
            if (!std::isfinite(change_px) || !plausible(w.shape_octave, octave_image.size(),
                                                        start_scale * level.frame_scale / octave_px, pose))
            {
                result.status = FitStatus::Diverged;
                break;
            }
            if (change_px < options.min_shape_change_px)
            {
                converged_last = true;
                break;
            }
        }
        to_octave.inverse().apply_into(w.shape_octave, w.shape_image);
        if (result.status == FitStatus::Diverged)
        {
            break;
        }
    }
    result.shape = w.shape_image;
    params_into(w.shape_image, result.params);
    if (result.status != FitStatus::Diverged)
    {
        result.status = converged_last ? FitStatus::Converged : FitStatus::MaxIterations;
    }

    // Quality at the finest level: the projected-out residual and the shape parameters' range.
    const AamLevel& fine = model_->levels.front();
    LevelState& s = w.levels.front();
    const int octave =
        choose_octave(align_similarity(fine.shape.mean, w.shape_image).scale(), w.pyramid.octave_count());
    octave_transform(octave).apply_into(w.shape_image, w.shape_octave);
    if (result.status != FitStatus::Diverged &&
        residual_at(fine, s, sampled_octave(w.pyramid, octave, w.shape_octave), w.shape_octave))
    {
        s.projection.noalias() = s.projected_out.transpose() * s.residual;
        s.residual.noalias() -= s.projected_out * s.projection;
        if (options.visible_quality)
        {
            triangle_visibility(fine.shape.mean, w.shape_octave, fine.warp, s.visibility);
            result.quality.residual = triangle_weighted_rms(fine.warp, s.residual.data(), s.visibility);
        }
        else
        {
            result.quality.residual = s.residual.norm() / std::sqrt(static_cast<float>(s.residual.size()));
        }
    }
    else
    {
        result.quality.residual = std::numeric_limits<float>::infinity();
    }
    const Eigen::VectorXf& sd = s.sd;
    result.quality.shape_sigma_max =
        result.params.shape.size() > 0 ? (result.params.shape.cwiseAbs().cwiseQuotient(sd)).maxCoeff() : 0.0f;
    const float r = result.quality.residual / 0.5f;
    result.quality.score =
        std::isfinite(r) ? std::exp(-r * r) * std::exp(-std::max(0.0f, result.quality.shape_sigma_max - 3.0f))
                         : 0.0f;
}

} // namespace facedrive::aam
