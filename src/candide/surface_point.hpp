// A point on the Candide-3 surface: a vertex, or a barycentric combination of two (edge), three
// (triangle) or four (e.g. the iris box whose mean is the pupil) vertices. Landmark schemes and the FDP table
// name their points this way, so a point that no vertex carries still moves with the mesh.
#pragma once

#include <Eigen/Core>
#include <array>

namespace facedrive::candide
{

struct SurfacePoint
{
    static constexpr int max_vertices = 4;
    std::array<int, max_vertices> vertices{0, 0, 0, 0};
    std::array<float, max_vertices> weights{1.0f, 0.0f, 0.0f, 0.0f}; // sum to 1; unused entries 0
    int count = 1;                                                   // vertices in use, 1..4

    [[nodiscard]] static SurfacePoint vertex(int v) { return SurfacePoint{{v, v, v, v}, {1, 0, 0, 0}, 1}; }

    // Position on a 3 x N or 2 x N vertex set.
    template <typename Derived>
    [[nodiscard]] auto on(const Eigen::MatrixBase<Derived>& shape) const
    {
        using Scalar = typename Derived::Scalar;
        Eigen::Matrix<Scalar, Derived::RowsAtCompileTime, 1> p = shape.col(vertices[0]) * Scalar(weights[0]);
        for (int i = 1; i < count; ++i)
        {
            p += shape.col(vertices[i]) * Scalar(weights[i]);
        }
        return p;
    }
};

} // namespace facedrive::candide
