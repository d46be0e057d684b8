// Local refinement: only coarse skin near the feature points is split, the mesh stays conforming (no
// T-junctions) and covers the same surface, and the original vertices keep their indices and positions.
#include "anatomy/local_refinement.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <map>

namespace facedrive::anatomy
{
namespace
{

// An n x n grid of unit squares in the z = 0 plane, two triangles each, all skin; FDP 2.2 at its centre.
AnatomyInput grid(int n)
{
    AnatomyInput in;
    in.positions.resize(3, (n + 1) * (n + 1));
    for (int y = 0; y <= n; ++y)
    {
        for (int x = 0; x <= n; ++x)
        {
            in.positions.col(y * (n + 1) + x) = Eigen::Vector3d(x, y, 0);
        }
    }
    in.triangles.resize(3, 2 * n * n);
    Eigen::Index t = 0;
    for (int y = 0; y < n; ++y)
    {
        for (int x = 0; x < n; ++x)
        {
            const auto a = static_cast<std::uint32_t>(y * (n + 1) + x), b = a + 1,
                       c = a + static_cast<std::uint32_t>(n + 1), d = c + 1;
            in.triangles.col(t++) = Eigen::Vector3<std::uint32_t>(a, b, d);
            in.triangles.col(t++) = Eigen::Vector3<std::uint32_t>(a, d, c);
        }
    }
    for (std::uint32_t v = 0; v < static_cast<std::uint32_t>(in.positions.cols()); ++v)
    {
        in.skin.push_back(v);
    }
    in.fdps["2.2"] = Eigen::Vector3d(n / 2.0, n / 2.0, 0);
    return in;
}

double area(const AnatomyInput& in)
{
    double total = 0;
    for (Eigen::Index t = 0; t < in.triangles.cols(); ++t)
    {
        const Eigen::Vector3d a = in.positions.col(in.triangles(0, t)),
                              b = in.positions.col(in.triangles(1, t)),
                              c = in.positions.col(in.triangles(2, t));
        total += 0.5 * (b - a).cross(c - a).z(); // signed: a flipped triangle would subtract
    }
    return total;
}

// Edges used by one triangle only (the outline, plus any T-junction).
std::size_t open_edges(const AnatomyInput& in)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    for (Eigen::Index t = 0; t < in.triangles.cols(); ++t)
    {
        for (int k = 0; k < 3; ++k)
        {
            ++uses[std::minmax(in.triangles(k, t), in.triangles((k + 1) % 3, t))];
        }
    }
    std::size_t open = 0;
    for (const auto& [edge, count] : uses)
    {
        open += count == 1 ? 1 : 0;
    }
    return open;
}

TEST(AnatomyRefinement, SplitsCoarseSkinNearTheFeaturePointsAndStaysConforming)
{
    const AnatomyInput in = grid(10);
    RefinementSpec spec;
    spec.fdps = {"2.2", "3.1"}; // 3.1 is not on this head: skipped
    spec.radius_es0 = 0.2;      // es0 = 10: radius 2 around the centre
    spec.max_edge_es0 = 0.05;   // 0.5: edges of 1 (diagonals 1.41), then halves of 0.71 are too long
    spec.max_rounds = 2;
    RefinementReport report;
    const AnatomyInput out = refine_locally(in, spec, 10.0, &report);
    EXPECT_EQ(report.rounds, 2);
    EXPECT_GT(report.added_vertices, 0u);
    ASSERT_EQ(out.positions.cols(), in.positions.cols() + static_cast<Eigen::Index>(report.added_vertices));
    EXPECT_EQ(out.positions.leftCols(in.positions.cols()), in.positions);
    EXPECT_EQ(out.skin.size(), static_cast<std::size_t>(out.positions.cols()));
    EXPECT_NEAR(area(out), area(in), 1e-9);
    EXPECT_EQ(open_edges(out), open_edges(in)); // no T-junction: only the outline is open
    // Far from the centre nothing changed: the corner square keeps its two triangles.
    int corner_triangles = 0;
    for (Eigen::Index t = 0; t < out.triangles.cols(); ++t)
    {
        const Eigen::Vector3d c =
            (out.positions.col(out.triangles(0, t)) + out.positions.col(out.triangles(1, t)) +
             out.positions.col(out.triangles(2, t))) /
            3.0;
        corner_triangles += (c.x() < 1 && c.y() < 1) ? 1 : 0;
    }
    EXPECT_EQ(corner_triangles, 2);
}

TEST(AnatomyRefinement, LeavesAFineEnoughMeshAlone)
{
    const AnatomyInput in = grid(6);
    RefinementSpec spec;
    spec.fdps = {"2.2"};
    spec.max_edge_es0 = 0.5; // es0 = 10: edges up to 5 are fine
    RefinementReport report;
    const AnatomyInput out = refine_locally(in, spec, 10.0, &report);
    EXPECT_EQ(report.rounds, 0);
    EXPECT_EQ(out.positions, in.positions);
    EXPECT_EQ(out.triangles, in.triangles);
}

TEST(AnatomyRefinement, SplitsBothSidesOfASeam)
{
    // Duplicate the grid's middle column (a UV seam): triangles right of it use the copies.
    AnatomyInput in = grid(4);
    const Eigen::Index n = 4, original = in.positions.cols();
    in.positions.conservativeResize(3, original + n + 1);
    std::map<std::uint32_t, std::uint32_t> copy;
    for (Eigen::Index y = 0; y <= n; ++y)
    {
        const auto v = static_cast<std::uint32_t>(y * (n + 1) + 2);
        copy[v] = static_cast<std::uint32_t>(original + y);
        in.positions.col(original + y) = in.positions.col(v);
        in.skin.push_back(copy[v]);
    }
    for (Eigen::Index t = 0; t < in.triangles.cols(); ++t)
    {
        const Eigen::Vector3d c =
            (in.positions.col(in.triangles(0, t)) + in.positions.col(in.triangles(1, t)) +
             in.positions.col(in.triangles(2, t))) /
            3.0;
        for (int k = 0; k < 3 && c.x() > 2; ++k)
        {
            if (copy.contains(in.triangles(k, t)))
            {
                in.triangles(k, t) = copy[in.triangles(k, t)];
            }
        }
    }
    const std::size_t seam_open = open_edges(in); // outline + both sides of the seam
    RefinementSpec spec;
    spec.fdps = {"2.2"};
    spec.radius_es0 = 0.1; // es0 = 10: only the triangles touching the centre (2, 2)
    spec.max_edge_es0 = 0.1;
    spec.max_rounds = 1;
    const AnatomyInput out = refine_locally(in, spec, 10.0);
    EXPECT_NEAR(area(out), area(in), 1e-9);
    // Each seam edge split on one side is split on the other: the seam's open edges double in number, and
    // no other edge opens.
    const std::size_t split_seam_edges = open_edges(out) - seam_open;
    EXPECT_EQ(split_seam_edges % 2, 0u);
    EXPECT_GT(split_seam_edges, 0u);
}

} // namespace
} // namespace facedrive::anatomy
