// The anatomical model on the two shared heads (ICT and Lee Perry-Smith, ../shared/assets): build-head's
// synthesis with no per-mesh code. Per target: the feature point reaches its reference value within 10%, the
// solver converged below its residual threshold, nothing is NaN, and few triangles turn over (creases); left/
// right pairs reach the same value. The worst lip frames of real streams (1.5 times the tracked franck.webm
// extremes) fold and stretch at most 1% of the triangles around the mouth, with the jaw open too.
#include "afm/blend.hpp"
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

// Triangles around the mouth (within 0.6 ES0 of the lip seam) that a frame turns over (folded: the normal
// against the neutral's) or stretches (area more than 4 times the neutral's): a lower lip hanging as a
// flap, or torn, shows as both.
struct LipDamage
{
    int folded = 0, stretched = 0, triangles = 0;
};

LipDamage lip_damage(const afm::FaceModel& model, const std::map<int, double>& values)
{
    mpeg4::FapFrame frame;
    for (const auto& [fap, value] : values)
    {
        frame.set(mpeg4::FapId{fap}, value);
    }
    afm::FapBlender blender(model);
    Eigen::Matrix3Xf q;
    blender.apply(blender.pose(frame), q);
    const auto& p = model.neutral.positions;
    const Eigen::Vector3f mouth = 0.5f * (model.fdp_positions.at("2.2") + model.fdp_positions.at("2.3"));
    const float radius = 0.6f * static_cast<float>(model.fapu.at("ES0"));
    LipDamage d;
    for (Eigen::Index k = 0; k < model.neutral.triangles.cols(); ++k)
    {
        const auto a = model.neutral.triangles(0, k), b = model.neutral.triangles(1, k),
                   c = model.neutral.triangles(2, k);
        if ((p.col(a) - mouth).norm() > radius)
        {
            continue;
        }
        const Eigen::Vector3f n0 = (p.col(b) - p.col(a)).cross(p.col(c) - p.col(a));
        const Eigen::Vector3f n1 = (q.col(b) - q.col(a)).cross(q.col(c) - q.col(a));
        if (n0.squaredNorm() <= 0)
        {
            continue;
        }
        ++d.triangles;
        d.folded += n0.dot(n1) <= 0 ? 1 : 0;
        d.stretched += n1.norm() > 4 * n0.norm() ? 1 : 0;
    }
    return d;
}

// The worst frames of real streams, 1.5 times over: the tracked franck.webm stream lowers the lower lip to
// FAP 5 = -644 (issue 17), so the whole lower lip at -966, alone, with the jaw open (768), and with a smile
// too. A hanging flap folds the lip over, a torn one stretches it: no frame may fold more than 1% of the
// triangles around the mouth, nor stretch more than 1% of them fourfold.
void check_worst_lip_frames(const afm::FaceModel& model)
{
    std::map<int, double> lower{{5, -966}, {10, -966}, {11, -966}, {52, -966}, {57, -966}, {58, -966}};
    std::map<int, double> open = lower, smile;
    open[3] = 768;
    smile = open;
    for (const int fap : {12, 13, 59, 60})
    {
        smile[fap] = 300;
    }
    for (const std::map<int, double>* frame : {&lower, &open, &smile})
    {
        const LipDamage d = lip_damage(model, *frame);
        const bool jaw = frame->count(3) != 0;
        ASSERT_GT(d.triangles, 50);
        EXPECT_LE(d.folded, static_cast<int>(0.01 * d.triangles))
            << d.folded << " of " << d.triangles << " lip triangles fold (open_jaw " << jaw << ")";
        EXPECT_LE(d.stretched, static_cast<int>(0.01 * d.triangles))
            << d.stretched << " of " << d.triangles << " lip triangles stretch 4x (open_jaw " << jaw << ")";
    }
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
        // Scanned heads crease a little where the skin folds at a mouth corner or against a closed eye (at
        // most 0.44% of the triangles on either head).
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

namespace facedrive::anatomy
{
namespace
{
afm::FaceModel lip_model(const char* head)
{
    const auto description =
        head::load_head_description(default_anatomy_data_dir().parent_path() / "heads" / head);
    BuildOptions options;
    options.faps = {3, 5, 10, 11, 12, 13, 52, 57, 58, 59, 60};
    return build_face_model(description, head::load_head_mesh(description), load_anatomy_config(), options);
}

// The lower lip at 1.5 times the tracked franck stream's extreme holds together on both heads, alone and
// with the jaw open (issue 17). Lee Perry-Smith's 2,838 triangles around the mouth, the lip alone: 259
// folded and 122 stretched before the lower lip's targets shared one field, then 17 and 28, now 3 and 0.
// With the jaw open (and the smile): 48 (45) stretched when the jaw's and the lower lip's fields dragged the
// corners down while the upper lip stayed (slivers at the commissures; 90 before the jaw's target held the
// lips), 3 (3) since those targets fade out around the corners (hold_feature_points_smoothly), with 6 (7)
// folded. ICT: 0 of 12,403 stretched in every frame, at most 72 folded (the lip alone).
TEST(AnatomySharedHeads, WorstLipFramesOfRealStreamsNeitherFoldNorStretch)
{
    for (const char* head : {"leeperrysmith.head.json", "ict.head.json"})
    {
        SCOPED_TRACE(head);
        check_worst_lip_frames(lip_model(head));
    }
}
} // namespace
} // namespace facedrive::anatomy
