#include "candide/visibility.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <utility>

namespace facedrive::candide
{
namespace
{

// candide3.wfm does not wind its triangles consistently (about 34 of 184 are reversed). Orient them: walk
// each connected component across shared edges, flipping a neighbour whose shared edge runs the same way,
// then flip the whole component so that its area-weighted normal points toward +Z (the viewer).
std::vector<std::array<int, 3>> oriented_triangles(const Model& model)
{
    auto tris = model.triangles;
    const std::size_t n = tris.size();
    std::map<std::pair<int, int>, std::vector<std::size_t>> by_edge;
    for (std::size_t i = 0; i < n; ++i)
    {
        for (int e = 0; e < 3; ++e)
        {
            const int a = tris[i][static_cast<std::size_t>(e)],
                      b = tris[i][static_cast<std::size_t>((e + 1) % 3)];
            by_edge[{std::min(a, b), std::max(a, b)}].push_back(i);
        }
    }
    const auto has_directed_edge = [](const std::array<int, 3>& t, int a, int b)
    {
        for (int e = 0; e < 3; ++e)
        {
            if (t[static_cast<std::size_t>(e)] == a && t[static_cast<std::size_t>((e + 1) % 3)] == b)
            {
                return true;
            }
        }
        return false;
    };
    std::vector<int> component(n, -1);
    int components = 0;
    for (std::size_t seed = 0; seed < n; ++seed)
    {
        if (component[seed] >= 0)
        {
            continue;
        }
        std::vector<std::size_t> stack{seed};
        component[seed] = components;
        while (!stack.empty())
        {
            const std::size_t i = stack.back();
            stack.pop_back();
            for (int e = 0; e < 3; ++e)
            {
                const int a = tris[i][static_cast<std::size_t>(e)],
                          b = tris[i][static_cast<std::size_t>((e + 1) % 3)];
                const auto& shared = by_edge[{std::min(a, b), std::max(a, b)}];
                if (shared.size() != 2)
                {
                    continue; // boundary or non-manifold edge: no orientation constraint
                }
                for (const std::size_t j : shared)
                {
                    if (j == i || component[j] >= 0)
                    {
                        continue;
                    }
                    if (has_directed_edge(tris[j], a, b))
                    {
                        std::swap(tris[j][1], tris[j][2]);
                    }
                    component[j] = components;
                    stack.push_back(j);
                }
            }
        }
        ++components;
    }
    std::vector<double> facing(static_cast<std::size_t>(components), 0.0);
    for (std::size_t i = 0; i < n; ++i)
    {
        const Eigen::Vector3f a = model.vertices.col(tris[i][0]), b = model.vertices.col(tris[i][1]),
                              c = model.vertices.col(tris[i][2]);
        facing[static_cast<std::size_t>(component[i])] += (b - a).cross(c - a).z();
    }
    for (std::size_t i = 0; i < n; ++i)
    {
        if (facing[static_cast<std::size_t>(component[i])] < 0)
        {
            std::swap(tris[i][1], tris[i][2]);
        }
    }
    return tris;
}

std::vector<int> facing_triangles(const std::vector<std::array<int, 3>>& tris, const Eigen::Matrix3Xd& g,
                                  double min_cos, double min_area_fraction)
{
    std::vector<double> cos_z(tris.size()), area(tris.size());
    double area_sum = 0;
    for (std::size_t i = 0; i < tris.size(); ++i)
    {
        const Eigen::Vector3d a = g.col(tris[i][0]), b = g.col(tris[i][1]), c = g.col(tris[i][2]);
        const Eigen::Vector3d normal = (b - a).cross(c - a);
        const double len = normal.norm();
        cos_z[i] = len > 0 ? normal.z() / len : 0.0;
        area[i] = 0.5 * normal.z(); // signed area projected on the image plane
        area_sum += std::abs(area[i]);
    }
    const double mean_area = tris.empty() ? 0.0 : area_sum / static_cast<double>(tris.size());
    std::vector<int> out;
    for (std::size_t i = 0; i < tris.size(); ++i)
    {
        if (cos_z[i] > min_cos && area[i] >= min_area_fraction * mean_area)
        {
            out.push_back(static_cast<int>(i));
        }
    }
    return out;
}

} // namespace

std::vector<std::array<int, 3>> consistently_oriented_triangles(const Model& model)
{
    return oriented_triangles(model);
}

std::vector<int> frontal_triangles(const Model& model, double min_cos, double min_area_fraction)
{
    return facing_triangles(oriented_triangles(model), model.vertices.cast<double>(), min_cos,
                            min_area_fraction);
}

std::vector<int> visible_triangles(const Model& model, const Eigen::Matrix3Xf& shape_3d, const Pose& pose,
                                   double min_cos)
{
    const Eigen::Matrix3Xd g = rotation_matrix(pose.rotation_rad) * shape_3d.cast<double>();
    return facing_triangles(oriented_triangles(model), g, min_cos, 0.0);
}

} // namespace facedrive::candide
