#include "aam/frame_selection.hpp"
#include "aam/similarity.hpp"
#include "synthetic_face.hpp"

#include <gtest/gtest.h>
#include <set>

namespace facedrive::aam
{
namespace
{

// A "clip": 200 frames, mostly a neutral shape with small noise, with short bursts of three distinct
// expressions and a few landmark failures; every frame under a different pose.
TEST(FrameSelection, PicksFramesFromEveryExpressionAndNoFailures)
{
    const testing::GridMesh mesh = testing::grid_mesh(5, 5, 10.0f);
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, 0.3f);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    std::vector<Eigen::Matrix2Xf> shapes;
    std::vector<int> kind; // 0 neutral, 1..3 expressions, 4 failure
    for (int i = 0; i < 200; ++i)
    {
        int k = 0;
        if (i >= 40 && i < 45)
            k = 1;
        if (i >= 100 && i < 104)
            k = 2;
        if (i >= 160 && i < 166)
            k = 3;
        if (i == 20 || i == 130)
            k = 4;
        Eigen::Matrix2Xf local = k == 1   ? testing::deformed(mesh, 8, 0)
                                 : k == 2 ? testing::deformed(mesh, 0, 8)
                                 : k == 3 ? testing::deformed(mesh, -6, -6)
                                          : mesh.vertices;
        for (Eigen::Index c = 0; c < local.cols(); ++c)
        {
            local(0, c) += noise(rng);
            local(1, c) += noise(rng);
        }
        if (k == 4)
        {
            local.row(0).reverse().swap(local.row(1)); // scrambled points
            local.col(3) *= 4.0f;
        }
        const Similarity pose = Similarity::from_scale_angle(1 + 0.3f * unit(rng), 0.2f * unit(rng),
                                                             100 * unit(rng), 50 * unit(rng));
        shapes.push_back(pose.apply(local));
        kind.push_back(k);
    }
    const std::vector<int> chosen = select_varied_shapes(shapes, 8);
    ASSERT_EQ(chosen.size(), 8u);
    EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
    std::set<int> kinds;
    for (int i : chosen)
    {
        kinds.insert(kind[static_cast<std::size_t>(i)]);
    }
    EXPECT_TRUE(kinds.count(0) && kinds.count(1) && kinds.count(2) && kinds.count(3));
    EXPECT_FALSE(kinds.count(4)) << "a landmark failure was selected";
    // The first 8 frames (all neutral) would cover one expression only.
}

TEST(FrameSelection, SmallInputs)
{
    EXPECT_TRUE(select_varied_shapes({}, 5).empty());
    const testing::GridMesh mesh = testing::grid_mesh(3, 3, 10.0f);
    EXPECT_EQ(select_varied_shapes({mesh.vertices}, 5), std::vector<int>{0});
    const std::vector<Eigen::Matrix2Xf> three = {mesh.vertices, testing::deformed(mesh, 3, 0),
                                                 testing::deformed(mesh, 0, 3)};
    EXPECT_EQ(select_varied_shapes(three, 10).size(), 3u);
}

} // namespace
} // namespace facedrive::aam
