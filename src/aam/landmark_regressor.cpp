// Cascaded linear regression of landmarks on HOG-like descriptors (landmark_regressor.hpp).
#include "aam/landmark_regressor.hpp"

#include "aam/similarity.hpp"
#include "core/error.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace facedrive::aam
{
namespace
{

constexpr int kCells = 4;                    // cells per window side
constexpr int kCellSamples = 4;              // samples per cell side
constexpr int kGrid = kCells * kCellSamples; // samples per window side
constexpr int kBins = 8;                     // unsigned orientations over [0, pi)
constexpr int kPerLandmark = kCells * kCells * kBins;

// atan2 to about 0.005 rad (a minimax polynomial on [0, 1]); the exact one dominates a descriptor's cost.
float fast_atan2(float y, float x)
{
    const float ax = std::abs(x), ay = std::abs(y);
    const float hi = std::max(ax, ay);
    if (hi == 0.0f)
    {
        return 0.0f;
    }
    const float a = std::min(ax, ay) / hi;
    const float s = a * a;
    float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
    if (ay > ax)
    {
        r = 0.5f * std::numbers::pi_v<float> - r;
    }
    if (x < 0)
    {
        r = std::numbers::pi_v<float> - r;
    }
    return y < 0 ? -r : r;
}

// Bilinear sample with the border replicated.
float sample(const cv::Mat& image, float x, float y)
{
    const float mx = static_cast<float>(image.cols - 1), my = static_cast<float>(image.rows - 1);
    x = std::clamp(x, 0.0f, mx);
    y = std::clamp(y, 0.0f, my);
    const int x0 = std::min(static_cast<int>(x), image.cols - 2 < 0 ? 0 : image.cols - 2);
    const int y0 = std::min(static_cast<int>(y), image.rows - 2 < 0 ? 0 : image.rows - 2);
    const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    const float* r0 = image.ptr<float>(y0);
    const float* r1 = image.ptr<float>(y1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

// points (2 x L) into the normalised frame of `to` and back.
void apply_similarity(const Similarity& t, const Eigen::Matrix2Xf& in, Eigen::Matrix2Xf& out)
{
    for (Eigen::Index i = 0; i < in.cols(); ++i)
    {
        out.col(i) = t.apply(Eigen::Vector2f(in.col(i)));
    }
}

} // namespace

LandmarkRegressor::LandmarkRegressor(std::vector<int> columns, Eigen::Matrix2Xf mean,
                                     std::vector<LandmarkRegressorStage> stages)
    : columns_(std::move(columns)), mean_(std::move(mean)), stages_(std::move(stages))
{
}

Eigen::Index LandmarkRegressor::descriptor_length() const noexcept
{
    return static_cast<Eigen::Index>(columns_.size()) * kPerLandmark;
}

void LandmarkRegressor::describe(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& points, float window_px,
                                 Eigen::Ref<Eigen::VectorXf> out) const
{
    assert(gray_f32.type() == CV_32FC1 && points.cols() == mean_.cols() && out.size() == descriptor_length());
    // The normalised frame's axes in the image: the linear part of T^-1, T = points -> mean.
    const Similarity inv = align_similarity(points, mean_).inverse();
    const float step = window_px / static_cast<float>(kGrid);
    const Eigen::Vector2f ex(step * (1 + inv.a), step * inv.b);  // one sample along the frame's x
    const Eigen::Vector2f ey(-step * inv.b, step * (1 + inv.a)); // and along its y
    std::array<float, (kGrid + 2) * (kGrid + 2)> patch{};
    for (Eigen::Index l = 0; l < points.cols(); ++l)
    {
        const float half = 0.5f * static_cast<float>(kGrid + 1);
        const Eigen::Vector2f origin = points.col(l) - half * ex - half * ey;
        for (int v = 0; v < kGrid + 2; ++v)
        {
            for (int u = 0; u < kGrid + 2; ++u)
            {
                const Eigen::Vector2f p = origin + static_cast<float>(u) * ex + static_cast<float>(v) * ey;
                patch[static_cast<std::size_t>(v * (kGrid + 2) + u)] = sample(gray_f32, p.x(), p.y());
            }
        }
        auto hist = out.segment(l * kPerLandmark, kPerLandmark);
        hist.setZero();
        for (int v = 1; v <= kGrid; ++v)
        {
            for (int u = 1; u <= kGrid; ++u)
            {
                const auto at = [&](int uu, int vv)
                { return patch[static_cast<std::size_t>(vv * (kGrid + 2) + uu)]; };
                float gx = at(u + 1, v) - at(u - 1, v);
                float gy = at(u, v + 1) - at(u, v - 1);
                if (gy < 0)
                {
                    gx = -gx;
                    gy = -gy;
                }
                const float magnitude = std::sqrt(gx * gx + gy * gy);
                const float position =
                    fast_atan2(gy, gx) * (static_cast<float>(kBins) / std::numbers::pi_v<float>)-0.5f;
                const float floor_bin = std::floor(position);
                const float frac = position - floor_bin;
                const int b0 = (static_cast<int>(floor_bin) + kBins) % kBins;
                const int b1 = (b0 + 1) % kBins;
                const int cell = ((v - 1) / kCellSamples) * kCells + (u - 1) / kCellSamples;
                hist[cell * kBins + b0] += (1 - frac) * magnitude;
                hist[cell * kBins + b1] += frac * magnitude;
            }
        }
        const float norm = hist.norm();
        if (norm > 0)
        {
            hist /= norm;
            hist = hist.cwiseMin(0.2f);
            const float again = hist.norm();
            if (again > 0)
            {
                hist /= again;
            }
        }
    }
}

void LandmarkRegressor::refine(const cv::Mat& gray_f32, Eigen::Matrix2Xf& landmarks, int stage_count)
{
    if (stages_.empty())
    {
        return;
    }
    const Eigen::Index n = static_cast<Eigen::Index>(columns_.size());
    points_.resize(2, n);
    moved_.resize(2, n);
    phi_.resize(descriptor_length());
    update_.resize(2 * n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        assert(columns_[static_cast<std::size_t>(i)] < landmarks.cols());
        points_.col(i) = landmarks.col(columns_[static_cast<std::size_t>(i)]);
    }
    const int count = stage_count < 0 ? static_cast<int>(stages_.size())
                                      : std::min(stage_count, static_cast<int>(stages_.size()));
    for (int k = 0; k < count; ++k)
    {
        const LandmarkRegressorStage& stage = stages_[static_cast<std::size_t>(k)];
        describe(gray_f32, points_, stage.window_px, phi_);
        update_.noalias() = stage.R * phi_;
        update_ += stage.b;
        const Similarity t = align_similarity(points_, mean_);
        apply_similarity(t, points_, moved_);
        moved_ += Eigen::Map<const Eigen::Matrix2Xf>(update_.data(), 2, n);
        apply_similarity(t.inverse(), moved_, points_);
    }
    for (Eigen::Index i = 0; i < n; ++i)
    {
        landmarks.col(columns_[static_cast<std::size_t>(i)]) = points_.col(i);
    }
}

LandmarkRegressor train_landmark_regressor(std::span<const cv::Mat> images,
                                           std::span<const Eigen::Matrix2Xf> landmarks,
                                           const LandmarkRegressorOptions& options)
{
    if (images.size() < 2 || images.size() != landmarks.size())
    {
        throw Error("landmark regressor: needs at least 2 images with one landmark set each (got " +
                    std::to_string(images.size()) + " images, " + std::to_string(landmarks.size()) +
                    " landmark sets)");
    }
    const Eigen::Index k = landmarks.front().cols();
    std::vector<int> columns;
    for (Eigen::Index c = 0; c < k; ++c)
    {
        bool everywhere = true;
        for (const Eigen::Matrix2Xf& l : landmarks)
        {
            everywhere = everywhere && l.cols() == k && l.col(c).allFinite();
        }
        if (everywhere)
        {
            columns.push_back(static_cast<int>(c));
        }
    }
    for (std::size_t i = 0; i < images.size(); ++i)
    {
        if (landmarks[i].cols() != k || images[i].type() != CV_32FC1)
        {
            throw Error("landmark regressor: image " + std::to_string(i) +
                        " is not one-channel float or its landmark count differs from the first's");
        }
    }
    if (columns.size() < 3)
    {
        throw Error("landmark regressor: fewer than 3 landmarks are annotated on every image");
    }
    const Eigen::Index n_points = static_cast<Eigen::Index>(columns.size());
    std::vector<Eigen::Matrix2Xf> truth;
    for (const Eigen::Matrix2Xf& l : landmarks)
    {
        Eigen::Matrix2Xf t(2, n_points);
        for (Eigen::Index i = 0; i < n_points; ++i)
        {
            t.col(i) = l.col(columns[static_cast<std::size_t>(i)]);
        }
        truth.push_back(std::move(t));
    }

    // Generalised Procrustes mean, centred, face_width_px wide.
    Eigen::Matrix2Xf mean = truth.front().colwise() - truth.front().rowwise().mean();
    const auto normalise = [&](Eigen::Matrix2Xf& m)
    {
        m = m.colwise() - m.rowwise().mean();
        const float width = m.row(0).maxCoeff() - m.row(0).minCoeff();
        m *= options.face_width_px / std::max(width, 1e-6f);
    };
    normalise(mean);
    std::vector<Eigen::Matrix2Xf> aligned(truth.size());
    for (int round = 0; round < 5; ++round)
    {
        Eigen::Matrix2Xf sum = Eigen::Matrix2Xf::Zero(2, n_points);
        for (std::size_t i = 0; i < truth.size(); ++i)
        {
            aligned[i] = align_similarity(truth[i], mean).apply(truth[i]);
            sum += aligned[i];
        }
        mean = sum / static_cast<float>(truth.size());
        normalise(mean);
    }
    for (std::size_t i = 0; i < truth.size(); ++i)
    {
        aligned[i] = align_similarity(truth[i], mean).apply(truth[i]);
    }

    // Perturbed starts.
    std::mt19937 rng(options.seed);
    std::uniform_real_distribution<float> blend(0.0f, options.blend_max);
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    std::uniform_int_distribution<std::size_t> other(0, truth.size() - 2);
    std::vector<std::size_t> image_of;
    std::vector<Eigen::Matrix2Xf> current;
    for (std::size_t i = 0; i < truth.size(); ++i)
    {
        const Similarity to_image = align_similarity(truth[i], mean).inverse();
        for (int s = 0; s < options.starts_per_image; ++s)
        {
            std::size_t j = other(rng);
            j += j >= i ? 1 : 0;
            Eigen::Matrix2Xf start = aligned[i] + blend(rng) * (aligned[j] - aligned[i]);
            const Eigen::Vector2f c = start.rowwise().mean();
            const Similarity jitter = Similarity::from_scale_angle(
                1 + options.scale_sigma * gauss(rng), options.rotation_sigma_rad * gauss(rng), 0, 0);
            const Eigen::Vector2f shift(options.translation_sigma * options.face_width_px * gauss(rng),
                                        options.translation_sigma * options.face_width_px * gauss(rng));
            start = (jitter.apply(Eigen::Matrix2Xf(start.colwise() - c)).colwise() + (c + shift)).eval();
            image_of.push_back(i);
            current.push_back(to_image.apply(start));
        }
    }

    LandmarkRegressor regressor(columns, mean, {});
    const Eigen::Index n = static_cast<Eigen::Index>(current.size());
    const Eigen::Index d = regressor.descriptor_length();
    Eigen::MatrixXf phi(n, d);
    Eigen::MatrixXf y(n, 2 * n_points);
    std::vector<LandmarkRegressorStage> stages;
    for (int stage = 0; stage < options.stages; ++stage)
    {
        const float t =
            options.stages > 1 ? static_cast<float>(stage) / static_cast<float>(options.stages - 1) : 0;
        LandmarkRegressorStage out;
        out.window_px = options.face_width_px * options.first_window *
                        std::pow(options.last_window / options.first_window, t);
        Eigen::VectorXf row(d);
        for (Eigen::Index s = 0; s < n; ++s)
        {
            const std::size_t i = image_of[static_cast<std::size_t>(s)];
            regressor.describe(images[i], current[static_cast<std::size_t>(s)], out.window_px, row);
            phi.row(s) = row.transpose();
            const Similarity to_frame = align_similarity(current[static_cast<std::size_t>(s)], mean);
            const Eigen::Matrix2Xf delta =
                to_frame.apply(truth[i]) - to_frame.apply(current[static_cast<std::size_t>(s)]);
            y.row(s) = Eigen::Map<const Eigen::VectorXf>(delta.data(), 2 * n_points).transpose();
        }
        const Eigen::RowVectorXf phi_mean = phi.colwise().mean();
        const Eigen::RowVectorXf y_mean = y.colwise().mean();
        phi.rowwise() -= phi_mean;
        y.rowwise() -= y_mean;
        Eigen::MatrixXd gram = (phi * phi.transpose()).cast<double>();
        const double lambda = options.ridge * gram.trace() / static_cast<double>(n);
        gram.diagonal().array() += lambda;
        const Eigen::MatrixXf alpha = gram.ldlt().solve(y.cast<double>()).cast<float>();
        out.R = (phi.transpose() * alpha).transpose();
        out.b = y_mean.transpose() - out.R * phi_mean.transpose();
        // Move the starts on: the next stage learns from where this one leaves them.
        for (Eigen::Index s = 0; s < n; ++s)
        {
            Eigen::Matrix2Xf& cur = current[static_cast<std::size_t>(s)];
            const Eigen::VectorXf update = out.R * (phi.row(s) + phi_mean).transpose() + out.b;
            const Similarity to_frame = align_similarity(cur, mean);
            const Eigen::Matrix2Xf moved =
                to_frame.apply(cur) + Eigen::Map<const Eigen::Matrix2Xf>(update.data(), 2, n_points);
            cur = to_frame.inverse().apply(moved);
        }
        stages.push_back(std::move(out));
    }
    return LandmarkRegressor(std::move(columns), std::move(mean), std::move(stages));
}

} // namespace facedrive::aam
