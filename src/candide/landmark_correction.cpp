#include "candide/landmark_correction.hpp"

#include "core/error.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace facedrive::candide
{
namespace
{

using Edge = std::pair<int, int>;

std::vector<Edge> unique_edges(std::span<const std::array<int, 3>> mesh)
{
    std::vector<Edge> edges;
    for (const auto& t : mesh)
    {
        for (int k = 0; k < 3; ++k)
        {
            const int a = t[static_cast<std::size_t>(k)];
            const int b = t[static_cast<std::size_t>((k + 1) % 3)];
            edges.emplace_back(std::min(a, b), std::max(a, b));
        }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
}

// Vertices in no triangle (Candide-3 has a few) are tied to their three nearest connected vertices, so they
// follow the field instead of staying behind.
std::vector<Edge> connect_isolated(std::vector<Edge> edges, const Eigen::Matrix2Xf& shape)
{
    const auto n = static_cast<std::size_t>(shape.cols());
    std::vector<bool> connected(n, false);
    for (const auto& [a, b] : edges)
    {
        connected[static_cast<std::size_t>(a)] = connected[static_cast<std::size_t>(b)] = true;
    }
    std::vector<Edge> added;
    for (std::size_t v = 0; v < n; ++v)
    {
        if (connected[v])
        {
            continue;
        }
        std::vector<std::pair<float, int>> by_distance;
        for (std::size_t u = 0; u < n; ++u)
        {
            if (connected[u])
            {
                by_distance.emplace_back(
                    (shape.col(static_cast<Eigen::Index>(u)) - shape.col(static_cast<Eigen::Index>(v)))
                        .squaredNorm(),
                    static_cast<int>(u));
            }
        }
        const std::size_t k = std::min<std::size_t>(3, by_distance.size());
        std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(k),
                          by_distance.end());
        for (std::size_t i = 0; i < k; ++i)
        {
            const int u = by_distance[i].second;
            added.emplace_back(std::min(u, static_cast<int>(v)), std::max(u, static_cast<int>(v)));
        }
    }
    edges.insert(edges.end(), added.begin(), added.end());
    std::sort(edges.begin(), edges.end());
    return edges;
}

// N x N random-walk Laplacian (I - D^-1 A) of the edge graph; isolated vertices get a zero row.
Eigen::MatrixXd random_walk_laplacian(const std::vector<Edge>& edges, int n)
{
    Eigen::MatrixXd adjacency = Eigen::MatrixXd::Zero(n, n);
    for (const auto& [a, b] : edges)
    {
        adjacency(a, b) = adjacency(b, a) = 1;
    }
    Eigen::MatrixXd laplacian = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
    {
        const double degree = adjacency.row(i).sum();
        if (degree > 0)
        {
            laplacian.row(i) = -adjacency.row(i) / degree;
            laplacian(i, i) = 1;
        }
    }
    return laplacian;
}

double signed_area(const Eigen::Matrix2Xf& s, const std::array<int, 3>& t)
{
    const Eigen::Vector2d a = s.col(t[0]).cast<double>();
    const Eigen::Vector2d u = s.col(t[1]).cast<double>() - a;
    const Eigen::Vector2d v = s.col(t[2]).cast<double>() - a;
    return 0.5 * (u.x() * v.y() - u.y() * v.x());
}

constexpr double degenerate_area_px2 = 1e-6;

} // namespace

double landmark_rms_px(const Eigen::Matrix2Xf& shape, const LandmarkScheme& scheme,
                       const Eigen::Matrix2Xf& landmarks)
{
    double sum = 0;
    int used = 0;
    for (int l = 0; l < scheme.landmark_count && l < landmarks.cols(); ++l)
    {
        const auto& point = scheme.points[static_cast<std::size_t>(l)];
        if (!point || !landmarks.col(l).allFinite())
        {
            continue;
        }
        sum += (point->on(shape) - landmarks.col(l)).squaredNorm();
        ++used;
    }
    return used > 0 ? std::sqrt(sum / used) : 0.0;
}

int count_flipped_triangles(const Eigen::Matrix2Xf& reference, const Eigen::Matrix2Xf& shape,
                            std::span<const std::array<int, 3>> checked)
{
    int flipped = 0;
    for (const auto& t : checked)
    {
        const double before = signed_area(reference, t);
        if (std::abs(before) >= degenerate_area_px2 && before * signed_area(shape, t) <= 0)
        {
            ++flipped;
        }
    }
    return flipped;
}

LandmarkCorrection correct_to_landmarks(const Eigen::Matrix2Xf& shape,
                                        std::span<const std::array<int, 3>> mesh,
                                        std::span<const std::array<int, 3>> checked,
                                        const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks,
                                        const LandmarkCorrectionOptions& options)
{
    if (landmarks.cols() != scheme.landmark_count)
    {
        throw Error("landmark correction: " + std::to_string(landmarks.cols()) +
                    " landmarks given, scheme '" + scheme.name + "' has " +
                    std::to_string(scheme.landmark_count));
    }
    const int n = static_cast<int>(shape.cols());
    for (const auto& t : mesh)
    {
        for (int v : t)
        {
            if (v < 0 || v >= n)
            {
                throw Error("landmark correction: a triangle uses vertex " + std::to_string(v) +
                            ", the shape has " + std::to_string(n));
            }
        }
    }

    // Landmark rows A (surface weights) and residuals r.
    std::vector<int> used_landmarks;
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        const auto& point = scheme.points[static_cast<std::size_t>(l)];
        if (point && landmarks.col(l).allFinite())
        {
            for (int k = 0; k < point->count; ++k)
            {
                if (point->vertices[static_cast<std::size_t>(k)] >= n)
                {
                    throw Error("landmark correction: scheme '" + scheme.name + "' landmark " +
                                std::to_string(l) + " uses a vertex the shape does not have");
                }
            }
            used_landmarks.push_back(l);
        }
    }
    const auto m = static_cast<Eigen::Index>(used_landmarks.size());
    if (m < 3)
    {
        throw Error("landmark correction: only " + std::to_string(m) +
                    " usable landmarks, at least 3 needed");
    }
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m, n);
    Eigen::MatrixXd r(m, 2);
    for (Eigen::Index i = 0; i < m; ++i)
    {
        const int l = used_landmarks[static_cast<std::size_t>(i)];
        const SurfacePoint& point = *scheme.points[static_cast<std::size_t>(l)];
        for (int k = 0; k < point.count; ++k)
        {
            a(i, point.vertices[static_cast<std::size_t>(k)]) += point.weights[static_cast<std::size_t>(k)];
        }
        r.row(i) = (landmarks.col(l) - point.on(shape)).cast<double>().transpose();
    }

    const std::vector<Edge> edges = connect_isolated(unique_edges(mesh), shape);
    const Eigen::MatrixXd laplacian = random_walk_laplacian(edges, n);
    const Eigen::MatrixXd fixed = laplacian.transpose() * laplacian +
                                  options.landmark_weight * a.transpose() * a +
                                  1e-9 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd rhs = options.landmark_weight * a.transpose() * r;
    std::vector<double> edge_weight(edges.size(), options.membrane_weight);

    LandmarkCorrection out;
    out.landmarks_used = static_cast<int>(m);
    out.rms_before_px = landmark_rms_px(shape, scheme, landmarks);
    Eigen::MatrixXd system(n, n);
    Eigen::LDLT<Eigen::MatrixXd> solver(n);
    for (int round = 0;; ++round)
    {
        system = fixed;
        for (std::size_t e = 0; e < edges.size(); ++e)
        {
            const auto [i, j] = edges[e];
            system(i, i) += edge_weight[e];
            system(j, j) += edge_weight[e];
            system(i, j) -= edge_weight[e];
            system(j, i) -= edge_weight[e];
        }
        solver.compute(system);
        const Eigen::MatrixXd d = solver.solve(rhs); // n x 2
        out.shape = shape + d.transpose().cast<float>();
        out.fold_rounds = round;
        out.folded_triangles = count_flipped_triangles(shape, out.shape, checked);
        if (out.folded_triangles == 0 || round >= options.max_fold_rounds)
        {
            break;
        }
        // Stiffen the edges of every folded triangle against stretching, then solve again.
        for (const auto& t : checked)
        {
            const double before = signed_area(shape, t);
            if (std::abs(before) < degenerate_area_px2 || before * signed_area(out.shape, t) > 0)
            {
                continue;
            }
            for (int k = 0; k < 3; ++k)
            {
                const Edge edge{
                    std::min(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]),
                    std::max(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)])};
                const auto it = std::lower_bound(edges.begin(), edges.end(), edge);
                if (it != edges.end() && *it == edge)
                {
                    double& w = edge_weight[static_cast<std::size_t>(it - edges.begin())];
                    w = std::max(10.0 * w, 1.0);
                }
            }
        }
    }
    out.rms_after_px = landmark_rms_px(out.shape, scheme, landmarks);
    return out;
}

} // namespace facedrive::candide
