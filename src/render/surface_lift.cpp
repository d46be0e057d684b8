#include "render/surface_lift.hpp"

#include <cmath>
#include <limits>

namespace facedrive::render
{
namespace
{

// Barycentric weights of the point where `ray` meets the plane of the triangle (Moller & Trumbore 1997);
// weights may be slightly outside [0, 1] when the ray passes just beside the triangle.
std::optional<Eigen::Vector3d> ray_triangle(const Eigen::ParametrizedLine<float, 3>& ray,
                                            const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            const Eigen::Vector3d& c)
{
    const Eigen::Vector3d origin = ray.origin().cast<double>(), dir = ray.direction().cast<double>();
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const Eigen::Vector3d p = dir.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14)
    {
        return std::nullopt;
    }
    const Eigen::Vector3d s = origin - a;
    const double u = s.dot(p) / det;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = dir.dot(q) / det;
    return Eigen::Vector3d(1.0 - u - v, u, v);
}

} // namespace

std::optional<SurfaceHit> lift_point(const Eigen::Vector2f& pixel, const RenderBuffers& buffers,
                                     const Camera& camera, const head::Mesh& mesh, int search_radius_px)
{
    const cv::Mat& ids = buffers.triangle_id;
    const int cx = static_cast<int>(std::floor(pixel.x())), cy = static_cast<int>(std::floor(pixel.y()));
    int best_x = -1, best_y = -1;
    float best_d2 = std::numeric_limits<float>::max();
    for (int dy = -search_radius_px; dy <= search_radius_px; ++dy)
    {
        for (int dx = -search_radius_px; dx <= search_radius_px; ++dx)
        {
            const int x = cx + dx, y = cy + dy;
            if (x < 0 || y < 0 || x >= ids.cols || y >= ids.rows || ids.at<int>(y, x) < 0)
            {
                continue;
            }
            const float d2 = static_cast<float>(dx * dx + dy * dy);
            if (d2 < best_d2)
            {
                best_d2 = d2;
                best_x = x;
                best_y = y;
            }
        }
    }
    if (best_x < 0)
    {
        return std::nullopt;
    }
    SurfaceHit hit;
    hit.triangle = static_cast<std::uint32_t>(ids.at<int>(best_y, best_x));
    hit.offset_px = std::sqrt(best_d2);
    // The exact query point when it falls on the mesh; the centre of the pixel used otherwise. The triangle
    // under that point may be a neighbour of the one rasterised at the pixel centre: try those around it and
    // keep the one the ray passes through (largest smallest barycentric weight).
    const Eigen::Vector2f used = best_d2 == 0.f ? pixel : Eigen::Vector2f(best_x + 0.5f, best_y + 0.5f);
    const auto ray = camera.pixel_ray(used.x(), used.y(), ids.cols, ids.rows);
    auto corners_of = [&](std::uint32_t t, Eigen::Vector3d(&c)[3])
    {
        for (int k = 0; k < 3; ++k)
        {
            c[k] = mesh.positions.col(mesh.triangles(k, t)).cast<double>();
        }
    };
    Eigen::Vector3d corners[3];
    std::optional<Eigen::Vector3d> weights;
    double best_min = -1e30;
    for (int dy = -1; dy <= 1; ++dy)
    {
        for (int dx = -1; dx <= 1; ++dx)
        {
            const int x = best_x + dx, y = best_y + dy;
            if (x < 0 || y < 0 || x >= ids.cols || y >= ids.rows || ids.at<int>(y, x) < 0)
            {
                continue;
            }
            const auto t = static_cast<std::uint32_t>(ids.at<int>(y, x));
            Eigen::Vector3d c[3];
            corners_of(t, c);
            const auto w = ray_triangle(ray, c[0], c[1], c[2]);
            if (w && w->minCoeff() > best_min + 1e-12)
            {
                best_min = w->minCoeff();
                weights = w;
                hit.triangle = t;
            }
        }
    }
    corners_of(hit.triangle, corners);
    if (weights)
    {
        // Inside up to rasterisation; clamp tiny excursions.
        Eigen::Vector3d w = weights->cwiseMax(0.0);
        hit.barycentric = w / w.sum();
    }
    else
    {
        // Edge-on triangle: use the depth buffer along the ray and the nearest corner.
        const float depth = buffers.depth.at<float>(best_y, best_x);
        const Eigen::Vector3f point =
            ray.pointAt(depth / ray.direction().dot((camera.target - camera.eye).normalized()));
        int nearest = 0;
        for (int k = 1; k < 3; ++k)
        {
            if ((corners[k].cast<float>() - point).norm() < (corners[nearest].cast<float>() - point).norm())
            {
                nearest = k;
            }
        }
        hit.barycentric = Eigen::Vector3d::Unit(nearest);
    }
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    int nearest = 0;
    for (int k = 0; k < 3; ++k)
    {
        p += hit.barycentric[k] * corners[k];
        if (hit.barycentric[k] > hit.barycentric[nearest])
        {
            nearest = k;
        }
    }
    hit.position = p.cast<float>();
    hit.nearest_vertex = mesh.triangles(nearest, hit.triangle);
    return hit;
}

std::vector<std::optional<SurfaceHit>> lift_points(const Eigen::Matrix2Xf& pixels,
                                                   const RenderBuffers& buffers, const Camera& camera,
                                                   const head::Mesh& mesh, int search_radius_px)
{
    std::vector<std::optional<SurfaceHit>> hits;
    hits.reserve(static_cast<std::size_t>(pixels.cols()));
    for (Eigen::Index i = 0; i < pixels.cols(); ++i)
    {
        hits.push_back(lift_point(pixels.col(i), buffers, camera, mesh, search_radius_px));
    }
    return hits;
}

} // namespace facedrive::render
