#include "anatomy/displacement_smoothing.hpp"

#include <gtest/gtest.h>

namespace facedrive::anatomy
{
namespace
{
// An n x n vertex grid split into triangles, plus one unconnected vertex at the end.
Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic> grid_triangles(std::uint32_t n)
{
    Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic> triangles(3, 2 * (n - 1) * (n - 1));
    Eigen::Index t = 0;
    for (std::uint32_t y = 0; y + 1 < n; ++y)
    {
        for (std::uint32_t x = 0; x + 1 < n; ++x)
        {
            const std::uint32_t v = y * n + x;
            triangles.col(t++) << v, v + 1, v + n;
            triangles.col(t++) << v + 1, v + n + 1, v + n;
        }
    }
    return triangles;
}
} // namespace

TEST(DisplacementSmoothing, GraphListsEachNeighbourOnce)
{
    const auto graph = vertex_graph(grid_triangles(3), 10);
    ASSERT_EQ(graph.offsets.size(), 11u);
    EXPECT_EQ(graph.offsets[1] - graph.offsets[0],
              2u); // corner: right and below (diagonals run the other way)
    EXPECT_EQ(graph.offsets[5] - graph.offsets[4], 6u);  // centre
    EXPECT_EQ(graph.offsets[10] - graph.offsets[9], 0u); // the unconnected vertex
}

TEST(DisplacementSmoothing, KeepsAConstantFieldAndFlattensASpike)
{
    constexpr std::uint32_t n = 9;
    const auto graph = vertex_graph(grid_triangles(n), n * n + 1);
    Eigen::Matrix3Xf constant = Eigen::Matrix3Xf::Zero(3, n * n + 1);
    constant.row(1).setConstant(2.0f);
    Eigen::Matrix3Xf smoothed = constant;
    smooth_displacements(graph, 20, smoothed);
    EXPECT_TRUE(smoothed.isApprox(constant, 1e-6f)) << "a rigid translation must stay one";

    Eigen::Matrix3Xf spike = Eigen::Matrix3Xf::Zero(3, n * n + 1);
    const std::uint32_t centre = (n / 2) * n + n / 2;
    spike(2, centre) = 1.0f;
    spike(0, n * n) = 5.0f; // unconnected: must keep its value
    smooth_displacements(graph, 5, spike);
    EXPECT_LT(spike(2, centre), 0.5f);
    EXPECT_GT(spike(2, centre + 1), 0.0f) << "the motion spreads to the neighbours";
    EXPECT_FLOAT_EQ(spike(2, 0), 0.0f) << "five steps do not reach the far corner";
    EXPECT_FLOAT_EQ(spike(0, n * n), 5.0f);
}

} // namespace facedrive::anatomy
