// Morph-target synthesis on the synthetic head (ANATOMY.md 4.2): per target the FAP's feature point moves
// by the reference value along the FAP's direction, motion is local, left/right targets mirror, no NaN, no
// flipped triangles, skin outside the bone and lips in front of the teeth, the solver's residual is small,
// and runs are deterministic.
#include "anatomy/anatomy_config.hpp"
#include "anatomy/edited_config.hpp"
#include "anatomy/quasi_static_solver.hpp"
#include "anatomy/synthesis.hpp"
#include "anatomy/synthetic_head.hpp"
#include "core/error.hpp"
#include "mpeg4/fap_frame.hpp"
#include "mpeg4/fap_table.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iostream>

namespace facedrive::anatomy
{
namespace
{
struct Fixture
{
    test::SyntheticHead head = test::make_synthetic_head(56, 84);
    AnatomyConfig config = load_anatomy_config();
    Synthesis synthesis = synthesise_targets(head.input, config);
};

const Fixture& fixture()
{
    static const Fixture f;
    return f;
}

bool is_jaw(const SynthesisedTarget& t)
{
    return t.report.generator.rfind("jaw", 0) == 0;
}

bool is_eye(const SynthesisedTarget& t)
{
    return t.report.generator.find("eyeball") != std::string::npos ||
           t.report.generator.find("pupil") != std::string::npos;
}

TEST(AnatomySynthesis, MakesTheTargetsTheHeadCanShow)
{
    const auto& f = fixture();
    for (const auto& t : f.synthesis.targets)
    {
        const auto& r = t.report;
        std::cout << "FAP " << r.fap << " " << r.name << " [" << r.generator << "] " << r.achieved_value
                  << "/" << r.reference_value << " off-axis " << r.off_axis << " it " << r.iterations
                  << " residual " << r.residual << " (limit " << r.residual_limit << ") " << r.warning
                  << "\n";
    }
    for (const auto& s : f.synthesis.skipped)
    {
        std::cout << "skipped: " << s << "\n";
    }
    EXPECT_GE(f.synthesis.targets.size(), 45u);
}

TEST(AnatomySynthesis, FeaturePointMovesByTheReferenceValueAlongTheFapDirection)
{
    const auto& f = fixture();
    for (const auto& t : f.synthesis.targets)
    {
        if (is_eye(t))
        {
            continue;
        }
        const auto& info = mpeg4::fap_info(mpeg4::FapId{t.fap});
        const auto node = f.synthesis.tissue.fdp_node.at(std::string(info.feature_point));
        const Eigen::Vector3d d = t.deltas.col(f.synthesis.tissue.node_vertex[node]);
        const double value =
            mpeg4::fap_value_from_displacement(mpeg4::FapId{t.fap}, d, f.synthesis.tissue.fapu);
        EXPECT_NEAR(value, t.reference_value, 0.1 * std::abs(t.reference_value)) << "FAP " << t.fap;
        // Mostly along the FAP's direction.
        const Eigen::Vector3d dir = info.direction.normalized();
        EXPECT_LT((d - d.dot(dir) * dir).norm(), 0.9 * d.norm()) << "FAP " << t.fap;
    }
}

// Posselt: opening rotates the jaw about the condyles, so the chin (and the incisal point) moves down and
// back, the condyles gliding forward as the opening grows.
TEST(AnatomySynthesis, JawOpensDownAndBack)
{
    const auto& f = fixture();
    const auto& tissue = f.synthesis.tissue;
    bool saw_open = false;
    for (const auto& t : f.synthesis.targets)
    {
        if (t.fap == 3)
        {
            saw_open = true;
            const Eigen::Vector3d d = t.deltas.col(tissue.node_vertex[tissue.fdp_node.at("2.1")]);
            EXPECT_LT(d.y(), 0) << "chin down";
            EXPECT_LT(d.z(), -0.1 * std::abs(d.y())) << "and back";
        }
    }
    EXPECT_TRUE(saw_open);
}

TEST(AnatomySynthesis, MotionIsLocal)
{
    const auto& f = fixture();
    const auto& in = f.head.input;
    const double es0 = f.synthesis.tissue.es0;
    for (const auto& t : f.synthesis.targets)
    {
        if (is_eye(t))
        {
            continue;
        }
        const auto& info = mpeg4::fap_info(mpeg4::FapId{t.fap});
        const Eigen::Vector3d fp = in.fdps.at(std::string(info.feature_point));
        const double max = t.deltas.colwise().norm().maxCoeff();
        double far = 0;
        for (const auto v : in.skin)
        {
            const Eigen::Vector3d p = in.positions.col(v);
            // Jaw targets: the upper head must stay; others: farther than one ES0 from the feature point.
            const bool is_far = is_jaw(t) ? p.y() > in.fdps.at("3.5").y() : (p - fp).norm() > 1.0 * es0;
            if (is_far)
            {
                far = std::max(far, t.deltas.col(v).norm());
            }
        }
        EXPECT_LT(far, 0.1 * max) << "FAP " << t.fap;
    }
}

TEST(AnatomySynthesis, LeftAndRightTargetsMirror)
{
    const auto& f = fixture();
    const std::vector<std::pair<int, int>> pairs = {
        {6, 7},   {12, 13}, {19, 20}, {21, 22}, {31, 32}, {33, 34}, {35, 36}, {37, 38},
        {39, 40}, {41, 42}, {53, 54}, {55, 56}, {57, 58}, {59, 60}, {61, 62}, {8, 9}};
    auto find = [&](int fap, bool negative) -> const SynthesisedTarget*
    {
        for (const auto& t : f.synthesis.targets)
        {
            if (t.fap == fap && (t.reference_value < 0) == negative)
            {
                return &t;
            }
        }
        return nullptr;
    };
    int compared = 0;
    for (const auto& [l, r] : pairs)
        for (const bool negative : {false, true})
        {
            const auto* a = find(l, negative);
            const auto* b = find(r, negative);
            if (a == nullptr && b == nullptr)
            {
                continue; // this pair has no target in this direction
            }
            ASSERT_TRUE(a != nullptr && b != nullptr) << l << "/" << r << (negative ? " (negative)" : "");
            ++compared;
            double err2 = 0;
            for (Eigen::Index v = 0; v < a->deltas.cols(); ++v)
            {
                Eigen::Vector3d m = a->deltas.col(v);
                m.x() = -m.x();
                err2 += (m - b->deltas.col(f.head.mirror[static_cast<std::size_t>(v)])).squaredNorm();
            }
            const double rms = std::sqrt(err2 / static_cast<double>(a->deltas.cols()));
            EXPECT_LT(rms, 0.02 * a->deltas.colwise().norm().maxCoeff()) << l << "/" << r;
        }
    EXPECT_GE(compared, static_cast<int>(pairs.size()));
}

TEST(AnatomySynthesis, TargetsAreValid)
{
    const auto& f = fixture();
    const auto& tissue = f.synthesis.tissue;
    const auto& in = f.head.input;
    const auto n = static_cast<Eigen::Index>(tissue.node_count);
    for (const auto& t : f.synthesis.targets)
    {
        ASSERT_TRUE(t.deltas.allFinite()) << "FAP " << t.fap;
        // No flipped skin triangle.
        int flipped = 0;
        for (Eigen::Index k = 0; k < tissue.triangles.cols(); ++k)
        {
            const auto a = tissue.node_vertex[tissue.triangles(0, k)],
                       b = tissue.node_vertex[tissue.triangles(1, k)],
                       c = tissue.node_vertex[tissue.triangles(2, k)];
            const Eigen::Vector3d p0 = in.positions.col(a), p1 = in.positions.col(b),
                                  p2 = in.positions.col(c);
            const Eigen::Vector3d q0 = p0 + t.deltas.col(a), q1 = p1 + t.deltas.col(b),
                                  q2 = p2 + t.deltas.col(c);
            const Eigen::Vector3d n0 = (p1 - p0).cross(p2 - p0);
            flipped += (n0.squaredNorm() > 0 && n0.dot((q1 - q0).cross(q2 - q0)) <= 0) ? 1 : 0;
        }
        // Squeezing muscles (corrugator, lips pressed together) fold the skin like a wrinkle: a handful of
        // sliver triangles at the fold may turn over, never more than 0.2% of the skin; the jaw swinging down
        // and back about the condyles folds the skin under the chin (0.34% on this head), as the shared
        // heads' bound of 0.5% allows.
        const double allowed = is_jaw(t) ? 0.005 : 0.002;
        EXPECT_LE(flipped, static_cast<int>(allowed * static_cast<double>(tissue.triangles.cols())))
            << "FAP " << t.fap << " (" << tissue.triangles.cols() << " triangles)";
        if (is_jaw(t) || is_eye(t))
        {
            continue;
        }
        // Skin outside the bone (muscle targets: the bone does not move), within 1% of the thickness.
        for (Eigen::Index i = 0; i < n; ++i)
        {
            const Eigen::Vector3d x =
                tissue.points.col(i) + t.deltas.col(tissue.node_vertex[static_cast<std::size_t>(i)]);
            const double gap = (x - tissue.points.col(2 * n + i)).dot(tissue.normals.col(i));
            ASSERT_GT(gap, -0.01 * tissue.thickness[i]) << "FAP " << t.fap << " node " << i;
        }
        // Lips in front of the teeth.
        for (const auto& c : tissue.teeth_contacts)
        {
            const Eigen::Vector3d x = tissue.points.col(c.node) + t.deltas.col(tissue.node_vertex[c.node]);
            EXPECT_GT((x - c.teeth_point).dot(c.normal), c.min_offset - 0.01 * tissue.es0) << "FAP " << t.fap;
        }
    }
}

TEST(AnatomySynthesis, SolverResidualFallsBelowItsThreshold)
{
    const auto& f = fixture();
    for (const auto& t : f.synthesis.targets)
    {
        if (is_eye(t))
        {
            continue;
        }
        // The threshold is tolerance x the residual of the same load on the undeformed tissue.
        EXPECT_TRUE(t.report.converged) << "FAP " << t.fap;
        EXPECT_LE(t.report.residual, t.report.residual_limit) << "FAP " << t.fap;
    }
}

TEST(AnatomySynthesis, NoLoadMeansNoMotion)
{
    const auto& f = fixture();
    const QuasiStaticSolver solver(f.synthesis.tissue, f.config.tissue.solver);
    const SolveResult r = solver.solve(Load{});
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.displacement.cwiseAbs().maxCoeff(), 0.0);
}

TEST(AnatomySynthesis, StartingFromAnEarlierSolvesContactsReachesTheSameEquilibrium)
{
    // The skin pressed inwards everywhere meets the bone at a couple of hundred nodes: the solve factors
    // those contacts in as they come, a few at a time as a low-rank update, many at once by refactoring. A
    // second solve of the same load that starts from the contacts the first one factored in (as calibration
    // rounds do) converges to the same equilibrium.
    const auto& f = fixture();
    const TissueModel& tissue = f.synthesis.tissue;
    const QuasiStaticSolver solver(tissue, f.config.tissue.solver);
    Load load;
    load.forces = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(tissue.unknown_count()), 3);
    for (std::size_t i = 0; i < tissue.node_count; ++i)
    {
        if (const auto u = tissue.unknown_of_point[i]; u >= 0)
        {
            load.forces.row(u) =
                -0.01 * tissue.es0 * tissue.normals.col(static_cast<Eigen::Index>(i)).transpose();
        }
    }
    const SolveResult cold = solver.solve(load);
    ASSERT_TRUE(cold.converged);
    ASSERT_GT(cold.contacts, 20) << "the load must bring contacts for this test to mean anything";
    ASSERT_TRUE(cold.refactored);
    ASSERT_NE(cold.contact_factor, nullptr);
    const SolveResult warm = solver.solve(load, nullptr, cold.contact_factor);
    ASSERT_TRUE(warm.converged);
    EXPECT_TRUE(warm.refactored);
    const double peak = cold.displacement.rowwise().norm().maxCoeff();
    ASSERT_GT(peak, 0.0);
    EXPECT_LT((warm.displacement - cold.displacement).rowwise().norm().maxCoeff(), 0.02 * peak);
    EXPECT_LE(std::abs(warm.contacts - cold.contacts), cold.contacts / 20);
}

TEST(AnatomySynthesis, RunsAreIdenticalWhateverTheThreadCount)
{
    const auto& f = fixture();
    SynthesisOptions one;
    one.faps = {12, 19, 3};
    one.threads = 1;
    SynthesisOptions two = one;
    two.threads = 2;
    const Synthesis a = synthesise_targets(f.head.input, f.config, one);
    const Synthesis b = synthesise_targets(f.head.input, f.config, two);
    ASSERT_EQ(a.targets.size(), 4u); // FAP 12 has a target per direction
    ASSERT_EQ(b.targets.size(), 4u);
    for (std::size_t k = 0; k < a.targets.size(); ++k)
    {
        EXPECT_EQ(a.targets[k].deltas, b.targets[k].deltas);
        // And the same as inside the full run.
        for (const auto& t : f.synthesis.targets)
        {
            if (t.fap == a.targets[k].fap && t.reference_value == a.targets[k].reference_value)
            {
                EXPECT_EQ(t.deltas, a.targets[k].deltas);
            }
        }
    }
}

TEST(AnatomyConfig, RejectsAnUnknownMuscleInATarget)
{
    const std::string error = config_error_after_editing_targets(
        "facedrive_anatomy_config_test", [](nlohmann::json& targets)
        { targets = nlohmann::json::parse(R"({"targets": [{"fap": 12, "muscles": ["no_such_muscle"]}]})"); });
    ASSERT_FALSE(error.empty()) << "expected an Error";
    EXPECT_NE(error.find("no_such_muscle"), std::string::npos) << error;
    EXPECT_NE(error.find("fap_targets.json"), std::string::npos) << error;
}
} // namespace
} // namespace facedrive::anatomy
