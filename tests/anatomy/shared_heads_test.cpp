// The anatomical model on the two shared heads (ICT and Lee Perry-Smith, ../shared/assets): build-head's
// synthesis with no per-mesh code. Per target: the feature point reaches its reference value within 10%, the
// solver converged below its residual threshold, nothing is NaN, and few triangles turn over (creases); left/
// right pairs reach the same value.
#include "anatomy/anatomy_config.hpp"
#include "anatomy/face_model_builder.hpp"
#include "core/assets.hpp"
#include "head/head_description.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>
#include <map>

namespace facedrive::anatomy
{
namespace
{
struct Built
{
    afm::FaceModel model;
    BuildReport report;
    head::Mesh mesh;
};

Built build(const char* head_file)
{
    const auto description =
        head::load_head_description(default_anatomy_data_dir().parent_path() / "heads" / head_file);
    Built b;
    b.mesh = head::load_head_mesh(description);
    b.model = build_face_model(description, b.mesh, load_anatomy_config(), {}, &b.report);
    return b;
}

int flipped_triangles(const afm::FaceModel& model, const afm::MorphTarget& t)
{
    int flipped = 0;
    const auto& p = model.neutral.positions;
    for (Eigen::Index k = 0; k < model.neutral.triangles.cols(); ++k)
    {
        const auto a = model.neutral.triangles(0, k), b = model.neutral.triangles(1, k),
                   c = model.neutral.triangles(2, k);
        const Eigen::Vector3f n0 = (p.col(b) - p.col(a)).cross(p.col(c) - p.col(a));
        const Eigen::Vector3f qa = p.col(a) + t.position_deltas.col(a),
                              qb = p.col(b) + t.position_deltas.col(b),
                              qc = p.col(c) + t.position_deltas.col(c);
        flipped += (n0.squaredNorm() > 0 && n0.dot((qb - qa).cross(qc - qa)) <= 0) ? 1 : 0;
    }
    return flipped;
}

void check(const Built& b, std::size_t min_targets)
{
    ASSERT_GE(b.model.targets.size(), min_targets);
    std::map<std::pair<int, bool>, double> reached; // (FAP, negative direction) -> value reached
    for (std::size_t k = 0; k < b.model.targets.size(); ++k)
    {
        const auto& t = b.model.targets[k];
        const auto& r = b.report.targets[k];
        ASSERT_TRUE(t.position_deltas.allFinite()) << "FAP " << t.fap;
        EXPECT_NEAR(r.achieved_value, r.reference_value, 0.1 * std::abs(r.reference_value))
            << "FAP " << t.fap;
        EXPECT_TRUE(r.converged) << "FAP " << t.fap << ": residual " << r.residual << " above "
                                 << r.residual_limit;
        const int flipped = flipped_triangles(b.model, t);
        // Scanned heads crease a little where the skin folds at a mouth corner or against a closed eye (at most
        // 0.44% of the triangles on either head).
        EXPECT_LE(flipped, static_cast<int>(0.005 * b.model.neutral.triangles.cols()))
            << "FAP " << t.fap << ": " << flipped << " of " << b.model.neutral.triangles.cols()
            << " triangles turn over";
        reached[{t.fap, t.reference_value < 0}] = r.achieved_value;
    }
    for (const auto& [l, r] : std::map<int, int>{{6, 7},
                                                 {8, 9},
                                                 {10, 11},
                                                 {12, 13},
                                                 {31, 32},
                                                 {33, 34},
                                                 {35, 36},
                                                 {37, 38},
                                                 {53, 54},
                                                 {55, 56},
                                                 {57, 58},
                                                 {59, 60}})
    {
        for (const bool negative : {false, true})
        {
            const std::pair<int, bool> left{l, negative}, right{r, negative};
            if (reached.contains(left) && reached.contains(right))
            {
                EXPECT_NEAR(reached[left], reached[right], 0.1 * std::abs(reached[left])) << l << "/" << r;
            }
        }
    }
}

TEST(AnatomySharedHeads, IctHeadGetsEveryTargetItCanShow)
{
    if (!std::filesystem::exists(assets_root() / "heads/ict/generic_neutral_mesh.obj"))
    {
        GTEST_SKIP() << "the ICT head asset is not installed";
    }
    check(build("ict.head.json"), 44);
}

TEST(AnatomySharedHeads, LeePerrySmithHeadGetsEveryTargetItCanShow)
{
    if (!std::filesystem::exists(assets_root() / "heads/leeperrysmith/LeePerrySmith.glb"))
    {
        GTEST_SKIP() << "the Lee Perry-Smith head asset is not installed";
    }
    check(build("leeperrysmith.head.json"), 40);
}
} // namespace
} // namespace facedrive::anatomy
