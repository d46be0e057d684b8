#include "candide/refined_mesh.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

namespace facedrive::candide
{
namespace
{

using Triangle = std::array<int, 3>;

// Bisects every triangle having u -> v or v -> u as an edge at vertex p, keeping the cyclic order (and so
// the orientation): (x0, x1, x2) with (x0, x1) the edge becomes (x0, p, x2) and (p, x1, x2).
void bisect(std::vector<Triangle>& triangles, int u, int v, int p)
{
    const std::size_t count = triangles.size();
    for (std::size_t i = 0; i < count; ++i)
    {
        const Triangle t = triangles[i];
        for (std::size_t k = 0; k < 3; ++k)
        {
            const int x0 = t[k], x1 = t[(k + 1) % 3], x2 = t[(k + 2) % 3];
            if ((x0 == u && x1 == v) || (x0 == v && x1 == u))
            {
                triangles[i] = {x0, p, x2};
                triangles.push_back({p, x1, x2});
                break;
            }
        }
    }
}

void check_vertex(int v, int vertex_count, const std::string& what)
{
    if (v < 0 || v >= vertex_count)
    {
        throw Error("refined mesh: " + what + " uses vertex " + std::to_string(v) + ", the mesh has " +
                    std::to_string(vertex_count));
    }
}

// An edge landmark as (a < b, t measured from a).
struct EdgeLandmark
{
    int landmark = 0;
    EdgeVertex edge;
    [[nodiscard]] float end_distance() const { return std::min(edge.t, 1.0f - edge.t); }
};

} // namespace

Eigen::Matrix2Xf extend_shape(const Eigen::Matrix2Xf& base_shape, int base_vertex_count,
                              std::span<const EdgeVertex> added)
{
    Eigen::Matrix2Xf out;
    extend_shape_into(base_shape, base_vertex_count, added, out);
    return out;
}

void extend_shape_into(const Eigen::Matrix2Xf& base_shape, int base_vertex_count,
                       std::span<const EdgeVertex> added, Eigen::Matrix2Xf& out)
{
    if (base_shape.cols() < base_vertex_count)
    {
        throw Error("refined mesh: a shape of " + std::to_string(base_shape.cols()) +
                    " points, the mesh has " + std::to_string(base_vertex_count) + " base vertices");
    }
    const Eigen::Index n = base_vertex_count + static_cast<Eigen::Index>(added.size());
    if (out.cols() != n)
    {
        out.resize(2, n);
    }
    out.leftCols(base_vertex_count) = base_shape.leftCols(base_vertex_count);
    for (std::size_t i = 0; i < added.size(); ++i)
    {
        const EdgeVertex& e = added[i];
        out.col(base_vertex_count + static_cast<Eigen::Index>(i)) =
            (1.0f - e.t) * base_shape.col(e.a) + e.t * base_shape.col(e.b);
    }
}

Eigen::Matrix2Xf RefinedMesh::extend(const Eigen::Matrix2Xf& base_shape) const
{
    return extend_shape(base_shape, base_vertex_count, added);
}

Model extend_model(const Model& model, std::span<const EdgeVertex> added)
{
    const int base = model.vertex_count();
    for (const EdgeVertex& e : added)
    {
        check_vertex(e.a, base, "an added vertex");
        check_vertex(e.b, base, "an added vertex");
    }
    Model out = model;
    out.vertices.conservativeResize(3, base + static_cast<Eigen::Index>(added.size()));
    for (std::size_t i = 0; i < added.size(); ++i)
    {
        const EdgeVertex& e = added[i];
        out.vertices.col(base + static_cast<Eigen::Index>(i)) =
            (1.0f - e.t) * model.vertices.col(e.a) + e.t * model.vertices.col(e.b);
    }
    for (auto* units : {&out.animation_units, &out.shape_units})
    {
        for (Unit& unit : *units)
        {
            Eigen::Matrix3Xf per_vertex = Eigen::Matrix3Xf::Zero(3, base);
            for (std::size_t r = 0; r < unit.vertices.size(); ++r)
            {
                per_vertex.col(unit.vertices[r]) += unit.displacements.col(static_cast<Eigen::Index>(r));
            }
            std::vector<Eigen::Vector3f> rows;
            for (std::size_t i = 0; i < added.size(); ++i)
            {
                const EdgeVertex& e = added[i];
                const Eigen::Vector3f d = (1.0f - e.t) * per_vertex.col(e.a) + e.t * per_vertex.col(e.b);
                if (!d.isZero())
                {
                    unit.vertices.push_back(base + static_cast<int>(i));
                    rows.push_back(d);
                }
            }
            const Eigen::Index old_rows = unit.displacements.cols();
            unit.displacements.conservativeResize(3, old_rows + static_cast<Eigen::Index>(rows.size()));
            for (std::size_t r = 0; r < rows.size(); ++r)
            {
                unit.displacements.col(old_rows + static_cast<Eigen::Index>(r)) = rows[r];
            }
        }
    }
    if (out.texture_coords.cols() == base)
    {
        out.texture_coords = extend_shape(model.texture_coords, base, added);
    }
    return out;
}

RefinedMesh refine_for_scheme(int base_vertex_count, std::span<const std::array<int, 3>> triangles,
                              std::span<const std::array<int, 3>> checked, const LandmarkScheme& scheme,
                              const RefinedMeshOptions& options)
{
    RefinedMesh mesh;
    mesh.base_vertex_count = base_vertex_count;
    mesh.triangles.assign(triangles.begin(), triangles.end());
    mesh.checked.assign(checked.begin(), checked.end());
    mesh.scheme = scheme;
    for (const auto* list : {&mesh.triangles, &mesh.checked})
    {
        for (const Triangle& t : *list)
        {
            for (int v : t)
            {
                check_vertex(v, base_vertex_count, "a triangle");
            }
        }
    }

    // Vertices that landmarks already sit on, and the landmarks part-way along an edge.
    std::vector<bool> claimed(static_cast<std::size_t>(base_vertex_count), false);
    std::vector<EdgeLandmark> on_edges;
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        const auto& point = scheme.points[static_cast<std::size_t>(l)];
        if (!point)
        {
            continue;
        }
        for (int k = 0; k < point->count; ++k)
        {
            check_vertex(point->vertices[static_cast<std::size_t>(k)], base_vertex_count,
                         "scheme '" + scheme.name + "' landmark " + std::to_string(l));
        }
        if (point->count == 1)
        {
            claimed[static_cast<std::size_t>(point->vertices[0])] = true;
        }
        else if (point->count == 2 && point->vertices[0] != point->vertices[1])
        {
            const bool forward = point->vertices[0] < point->vertices[1];
            EdgeLandmark e;
            e.landmark = l;
            e.edge.a = forward ? point->vertices[0] : point->vertices[1];
            e.edge.b = forward ? point->vertices[1] : point->vertices[0];
            e.edge.t = forward ? point->weights[1] : point->weights[0];
            on_edges.push_back(e);
        }
    }
    // Landmarks nearest an edge end first: they have the first claim on it.
    std::stable_sort(on_edges.begin(), on_edges.end(),
                     [](const EdgeLandmark& x, const EdgeLandmark& y)
                     { return x.end_distance() < y.end_distance(); });

    // Per edge, the vertices along it by fraction: {0: a, 1: b, t_i: added}.
    std::map<std::pair<int, int>, std::map<float, int>> chains;
    for (const EdgeLandmark& e : on_edges)
    {
        auto& point = mesh.scheme.points[static_cast<std::size_t>(e.landmark)];
        const int end = e.edge.t < 0.5f ? e.edge.a : e.edge.b;
        if (e.end_distance() < options.snap_fraction && !claimed[static_cast<std::size_t>(end)])
        {
            claimed[static_cast<std::size_t>(end)] = true;
            point = SurfacePoint::vertex(end);
            continue;
        }
        auto& chain = chains[{e.edge.a, e.edge.b}];
        if (chain.empty())
        {
            chain = {{0.0f, e.edge.a}, {1.0f, e.edge.b}};
        }
        int vertex = -1;
        for (const auto& [t, v] : chain)
        {
            if (v >= base_vertex_count && std::abs(t - e.edge.t) < options.merge_fraction)
            {
                vertex = v;
            }
        }
        if (vertex < 0)
        {
            vertex = mesh.vertex_count();
            mesh.added.push_back(e.edge);
            const auto next = chain.upper_bound(e.edge.t);
            const int u = std::prev(next)->second, v = next->second;
            bisect(mesh.triangles, u, v, vertex);
            bisect(mesh.checked, u, v, vertex);
            chain.emplace(e.edge.t, vertex);
        }
        point = SurfacePoint::vertex(vertex);
    }
    return mesh;
}

RefinedMesh mesh_for_scheme(int base_vertex_count, std::span<const std::array<int, 3>> triangles,
                            std::span<const std::array<int, 3>> checked, const LandmarkScheme& scheme)
{
    if (scheme.refine_aam_mesh)
    {
        return refine_for_scheme(base_vertex_count, triangles, checked, scheme);
    }
    // Refining with no landmark to place validates the same way and adds nothing.
    LandmarkScheme none = scheme;
    std::fill(none.points.begin(), none.points.end(), std::nullopt);
    RefinedMesh mesh = refine_for_scheme(base_vertex_count, triangles, checked, none);
    mesh.scheme = scheme;
    return mesh;
}

} // namespace facedrive::candide
