#include "candide/landmark_correction.hpp"

#include "core/error.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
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

namespace
{

void check_inputs(const Eigen::Matrix2Xf& shape, std::span<const std::array<int, 3>> mesh,
                  const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks)
{
    if (landmarks.cols() != scheme.landmark_count)
    {
        throw Error("landmark correction: " + std::to_string(landmarks.cols()) +
                    " landmarks given, scheme '" + scheme.name + "' has " +
                    std::to_string(scheme.landmark_count));
    }
    const auto n = static_cast<int>(shape.cols());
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
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        const auto& point = scheme.points[static_cast<std::size_t>(l)];
        for (int k = 0; point && k < point->count; ++k)
        {
            if (point->vertices[static_cast<std::size_t>(k)] >= n)
            {
                throw Error("landmark correction: scheme '" + scheme.name + "' landmark " +
                            std::to_string(l) + " uses a vertex the shape does not have");
            }
        }
    }
}

std::array<Edge, 3> triangle_edges(const std::array<int, 3>& t)
{
    std::array<Edge, 3> out;
    for (std::size_t k = 0; k < 3; ++k)
    {
        out[k] = {std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])};
    }
    return out;
}

} // namespace

namespace
{

// The field's system: the membrane term of the edges, and one landmark's penalty w |A_l d - r_l|^2 (its
// quadratic part; the caller adds w A_l^T r_l to the right-hand side).
void add_membrane(const std::vector<Edge>& edges, const std::vector<double>& edge_weight,
                  Eigen::MatrixXd& system)
{
    for (std::size_t e = 0; e < edges.size(); ++e)
    {
        const auto [i, j] = edges[e];
        system(i, i) += edge_weight[e];
        system(j, j) += edge_weight[e];
        system(i, j) -= edge_weight[e];
        system(j, i) -= edge_weight[e];
    }
}

void add_penalty(const SurfacePoint& point, double weight, Eigen::MatrixXd& system)
{
    for (int p = 0; p < point.count; ++p)
    {
        const double wp = weight * point.weights[static_cast<std::size_t>(p)];
        for (int q = 0; q < point.count; ++q)
        {
            system(point.vertices[static_cast<std::size_t>(p)],
                   point.vertices[static_cast<std::size_t>(q)]) +=
                wp * point.weights[static_cast<std::size_t>(q)];
        }
    }
}

// The field for the free vertices: system * d = rhs with the rows of the fixed vertices (`fixed`) held at
// `fixed_value` (their columns moved to the right-hand side). rhs and fixed_value are N x c.
Eigen::MatrixXd solve_free(const Eigen::MatrixXd& system, const Eigen::MatrixXd& rhs,
                           const std::vector<bool>& fixed, const Eigen::MatrixXd& fixed_value)
{
    std::vector<int> free_vertices;
    for (Eigen::Index v = 0; v < system.rows(); ++v)
    {
        if (!fixed[static_cast<std::size_t>(v)])
        {
            free_vertices.push_back(static_cast<int>(v));
        }
    }
    const Eigen::MatrixXd moved = rhs - system * fixed_value;
    const auto f = static_cast<Eigen::Index>(free_vertices.size());
    Eigen::MatrixXd reduced(f, f);
    Eigen::MatrixXd reduced_rhs(f, rhs.cols());
    for (Eigen::Index i = 0; i < f; ++i)
    {
        const int vi = free_vertices[static_cast<std::size_t>(i)];
        reduced_rhs.row(i) = moved.row(vi);
        for (Eigen::Index j = 0; j < f; ++j)
        {
            reduced(i, j) = system(vi, free_vertices[static_cast<std::size_t>(j)]);
        }
    }
    Eigen::MatrixXd d = fixed_value;
    if (f > 0)
    {
        const Eigen::MatrixXd d_free = reduced.ldlt().solve(reduced_rhs);
        for (Eigen::Index i = 0; i < f; ++i)
        {
            d.row(free_vertices[static_cast<std::size_t>(i)]) = d_free.row(i);
        }
    }
    return d;
}

// The mesh-graph field described in the header.
LandmarkCorrection mesh_field_correction(const Eigen::Matrix2Xf& shape,
                                         std::span<const std::array<int, 3>> mesh,
                                         std::span<const std::array<int, 3>> checked,
                                         const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks,
                                         const LandmarkCorrectionOptions& options)
{
    const auto n = static_cast<int>(shape.cols());
    std::vector<int> used;
    std::vector<int> on_vertex(static_cast<std::size_t>(n), 0);
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        const auto& point = scheme.points[static_cast<std::size_t>(l)];
        if (point && landmarks.col(l).allFinite())
        {
            used.push_back(l);
            for (int k = 0; k < point->count; ++k)
            {
                ++on_vertex[static_cast<std::size_t>(point->vertices[static_cast<std::size_t>(k)])];
            }
        }
    }
    if (used.size() < 3)
    {
        throw Error("landmark correction: only " + std::to_string(used.size()) +
                    " usable landmarks, at least 3 needed");
    }
    // A landmark alone on a vertex (no other landmark uses it) fixes that vertex (hard) until a folded
    // triangle releases it; on Candide-3's own chains, where edge landmarks share the vertices, all stay
    // penalties so that they are met in the least-squares sense together.
    std::vector<bool> fixed(static_cast<std::size_t>(n), false);
    Eigen::MatrixXd fixed_displacement = Eigen::MatrixXd::Zero(n, 2);
    for (int l : used)
    {
        const SurfacePoint& point = *scheme.points[static_cast<std::size_t>(l)];
        if (point.count == 1 && on_vertex[static_cast<std::size_t>(point.vertices[0])] == 1)
        {
            fixed[static_cast<std::size_t>(point.vertices[0])] = true;
            fixed_displacement.row(point.vertices[0]) =
                (landmarks.col(l) - point.on(shape)).cast<double>().transpose();
        }
    }

    const std::vector<Edge> edges = connect_isolated(unique_edges(mesh), shape);
    const Eigen::MatrixXd laplacian = random_walk_laplacian(edges, n);
    const Eigen::MatrixXd bending =
        laplacian.transpose() * laplacian + 1e-9 * Eigen::MatrixXd::Identity(n, n);
    std::vector<double> edge_weight(edges.size(), options.membrane_weight);

    LandmarkCorrection out;
    out.landmarks_used = static_cast<int>(used.size());
    out.rms_before_px = landmark_rms_px(shape, scheme, landmarks);
    Eigen::MatrixXd system(n, n);
    Eigen::MatrixXd rhs(n, 2);
    for (int round = 0;; ++round)
    {
        // Bending + membrane + the penalties of the landmarks that fix no vertex.
        system = bending;
        add_membrane(edges, edge_weight, system);
        rhs.setZero();
        for (int l : used)
        {
            const SurfacePoint& point = *scheme.points[static_cast<std::size_t>(l)];
            if (point.count == 1 && fixed[static_cast<std::size_t>(point.vertices[0])])
            {
                continue;
            }
            const Eigen::RowVector2d residual =
                (landmarks.col(l) - point.on(shape)).cast<double>().transpose();
            add_penalty(point, options.landmark_weight, system);
            for (int p = 0; p < point.count; ++p)
            {
                rhs.row(point.vertices[static_cast<std::size_t>(p)]) +=
                    options.landmark_weight * point.weights[static_cast<std::size_t>(p)] * residual;
            }
        }
        const Eigen::MatrixXd d = solve_free(system, rhs, fixed, fixed_displacement);
        out.shape = shape + d.transpose().cast<float>();
        out.fold_rounds = round;
        out.folded_triangles = count_flipped_triangles(shape, out.shape, checked);
        if (out.folded_triangles == 0 || round >= options.max_fold_rounds)
        {
            break;
        }
        // Each folded triangle: stiffen its edges against stretching; once they are stiff and it still
        // folds, release its fixed vertices (their landmarks become stiff penalties), then solve again.
        for (const auto& t : checked)
        {
            const double before = signed_area(shape, t);
            if (std::abs(before) < degenerate_area_px2 || before * signed_area(out.shape, t) > 0)
            {
                continue;
            }
            bool stiff = true;
            for (const Edge& edge : triangle_edges(t))
            {
                const auto it = std::lower_bound(edges.begin(), edges.end(), edge);
                if (it != edges.end() && *it == edge)
                {
                    double& w = edge_weight[static_cast<std::size_t>(it - edges.begin())];
                    stiff = stiff && w >= options.release_stiffness;
                    w = std::max(10.0 * w, 1.0);
                }
            }
            for (int v : t)
            {
                if (stiff)
                {
                    fixed[static_cast<std::size_t>(v)] = false;
                    fixed_displacement.row(v).setZero();
                }
            }
        }
    }
    out.rms_after_px = landmark_rms_px(out.shape, scheme, landmarks);
    return out;
}

// The thin-plate spline of the landmark residuals in the image plane (Bookstein 1989), evaluated at every
// vertex: d(x) = c + A x + sum_i w_i U(|x - p_i|), U(r) = r^2 log r, through every landmark's residual
// (a landmark on one vertex is met exactly). Smooth across the mesh whatever its local density, so a large
// residual at a vertex among small triangles (a nostril, a mouth corner) moves its neighbours with it.
LandmarkCorrection plane_spline_correction(const Eigen::Matrix2Xf& shape,
                                           std::span<const std::array<int, 3>> checked,
                                           const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks)
{
    std::vector<Eigen::Vector2d> at;
    std::vector<Eigen::Vector2d> residual;
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        const auto& point = scheme.points[static_cast<std::size_t>(l)];
        if (point && landmarks.col(l).allFinite())
        {
            at.push_back(point->on(shape).cast<double>());
            residual.push_back((landmarks.col(l) - point->on(shape)).cast<double>());
        }
    }
    const auto m = static_cast<Eigen::Index>(at.size());
    const auto kernel = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b)
    {
        const double r2 = (a - b).squaredNorm();
        return r2 > 0 ? 0.5 * r2 * std::log(r2) : 0.0;
    };
    // [K + lambda I, P; P^T, 0] [w; a] = [r; 0], with a tiny lambda against coincident landmarks.
    Eigen::MatrixXd system = Eigen::MatrixXd::Zero(m + 3, m + 3);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m + 3, 2);
    for (Eigen::Index i = 0; i < m; ++i)
    {
        for (Eigen::Index j = 0; j < m; ++j)
        {
            system(i, j) = kernel(at[static_cast<std::size_t>(i)], at[static_cast<std::size_t>(j)]);
        }
        system(i, i) += 1e-6;
        system(i, m) = system(m, i) = 1;
        system(i, m + 1) = system(m + 1, i) = at[static_cast<std::size_t>(i)].x();
        system(i, m + 2) = system(m + 2, i) = at[static_cast<std::size_t>(i)].y();
        rhs.row(i) = residual[static_cast<std::size_t>(i)].transpose();
    }
    const Eigen::MatrixXd coefficients = system.colPivHouseholderQr().solve(rhs);
    LandmarkCorrection out;
    out.landmarks_used = static_cast<int>(m);
    out.rms_before_px = landmark_rms_px(shape, scheme, landmarks);
    out.shape = shape;
    for (Eigen::Index v = 0; v < shape.cols(); ++v)
    {
        const Eigen::Vector2d x = shape.col(v).cast<double>();
        Eigen::RowVector2d d =
            coefficients.row(m) + x.x() * coefficients.row(m + 1) + x.y() * coefficients.row(m + 2);
        for (Eigen::Index i = 0; i < m; ++i)
        {
            d += kernel(x, at[static_cast<std::size_t>(i)]) * coefficients.row(i);
        }
        out.shape.col(v) += d.transpose().cast<float>();
    }
    out.folded_triangles = count_flipped_triangles(shape, out.shape, checked);
    out.rms_after_px = landmark_rms_px(out.shape, scheme, landmarks);
    return out;
}

} // namespace

Eigen::MatrixXf correction_map(const Eigen::Matrix2Xf& reference, std::span<const std::array<int, 3>> mesh,
                               std::span<const SurfacePoint> points, const LandmarkCorrectionOptions& options)
{
    const auto n = static_cast<int>(reference.cols());
    const auto l_count = static_cast<Eigen::Index>(points.size());
    if (points.size() < 3)
    {
        throw Error("landmark correction map: " + std::to_string(points.size()) +
                    " landmarks given, at least 3 needed");
    }
    for (const auto& t : mesh)
    {
        for (int v : t)
        {
            if (v < 0 || v >= n)
            {
                throw Error("landmark correction map: a triangle uses vertex " + std::to_string(v) +
                            ", the shape has " + std::to_string(n));
            }
        }
    }
    std::vector<int> on_vertex(static_cast<std::size_t>(n), 0);
    for (const SurfacePoint& point : points)
    {
        for (int k = 0; k < point.count; ++k)
        {
            const int v = point.vertices[static_cast<std::size_t>(k)];
            if (v < 0 || v >= n)
            {
                throw Error("landmark correction map: a landmark uses vertex " + std::to_string(v) +
                            ", the shape has " + std::to_string(n));
            }
            ++on_vertex[static_cast<std::size_t>(v)];
        }
    }
    // As mesh_field_correction's first round: a landmark alone on a vertex fixes it (fixed(v, l) = 1: d_v
    // = r_l), the others are penalties (rhs = penalty * r); the free vertices solve reduced * d_free =
    // (penalty - system * fixed)_free * r.
    const std::vector<Edge> edges = connect_isolated(unique_edges(mesh), reference);
    const Eigen::MatrixXd laplacian = random_walk_laplacian(edges, n);
    Eigen::MatrixXd system = laplacian.transpose() * laplacian + 1e-9 * Eigen::MatrixXd::Identity(n, n);
    add_membrane(edges, std::vector<double>(edges.size(), options.membrane_weight), system);
    Eigen::MatrixXd fixed = Eigen::MatrixXd::Zero(n, l_count);
    Eigen::MatrixXd penalty = Eigen::MatrixXd::Zero(n, l_count);
    std::vector<bool> is_fixed(static_cast<std::size_t>(n), false);
    for (Eigen::Index l = 0; l < l_count; ++l)
    {
        const SurfacePoint& point = points[static_cast<std::size_t>(l)];
        if (point.count == 1 && on_vertex[static_cast<std::size_t>(point.vertices[0])] == 1)
        {
            is_fixed[static_cast<std::size_t>(point.vertices[0])] = true;
            fixed(point.vertices[0], l) = 1;
            continue;
        }
        add_penalty(point, options.landmark_weight, system);
        for (int p = 0; p < point.count; ++p)
        {
            penalty(point.vertices[static_cast<std::size_t>(p)], l) +=
                options.landmark_weight * point.weights[static_cast<std::size_t>(p)];
        }
    }
    return solve_free(system, penalty, is_fixed, fixed).cast<float>();
}

LandmarkCorrection correct_to_landmarks(const Eigen::Matrix2Xf& shape,
                                        std::span<const std::array<int, 3>> mesh,
                                        std::span<const std::array<int, 3>> checked,
                                        const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks,
                                        const LandmarkCorrectionOptions& options)
{
    check_inputs(shape, mesh, scheme, landmarks);
    LandmarkCorrection field = mesh_field_correction(shape, mesh, checked, scheme, landmarks, options);
    if (field.rms_after_px <= options.exact_px)
    {
        return field;
    }
    // Landmarks the mesh field had to give up to keep a triangle: the plane spline, if it keeps them all
    // and folds nothing.
    // and folds nothing, then the mesh field from there for what the spline's straight edges leave.
    LandmarkCorrection spline = plane_spline_correction(shape, checked, scheme, landmarks);
    if (spline.folded_triangles != 0)
    {
        return field;
    }
    LandmarkCorrection both = mesh_field_correction(spline.shape, mesh, checked, scheme, landmarks, options);
    both.rms_before_px = field.rms_before_px;
    both.fold_rounds += field.fold_rounds;
    LandmarkCorrection& best =
        both.folded_triangles == 0 && both.rms_after_px < spline.rms_after_px ? both : spline;
    return best.rms_after_px < field.rms_after_px ? best : field;
}

} // namespace facedrive::candide
