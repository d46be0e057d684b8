// The AAM mesh refined for a landmark scheme (issue 15): every landmark on its own vertex at the surface
// point the scheme names (or within the snap distance of it), the split triangles tiling the same area with
// the same orientation, added vertices moving with Candide's units, and bad input refused.
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/refined_mesh.hpp"
#include "candide/visibility.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>
#include <set>

namespace facedrive::candide
{
namespace
{

struct Frontal
{
    Model model = load_default_model();
    std::vector<std::array<int, 3>> frontal;
    Eigen::Matrix2Xf shape; // the neutral mesh seen frontally, image y down

    Frontal()
    {
        for (int t : frontal_triangles(model))
        {
            frontal.push_back(model.triangles[static_cast<std::size_t>(t)]);
        }
        shape = 100.0f * model.vertices.topRows<2>();
        shape.row(1) *= -1.0f;
    }
};

double signed_area(const Eigen::Matrix2Xf& s, const std::array<int, 3>& t)
{
    const Eigen::Vector2f u = s.col(t[1]) - s.col(t[0]), v = s.col(t[2]) - s.col(t[0]);
    return 0.5 * (u.x() * v.y() - u.y() * v.x());
}

// The schemes' files say which are trained on a refined mesh: cootes58 is, ibug68 (dlib's automatic
// points, which fold the refined eye and nose triangles) keeps Candide-3's own mesh and scheme.
TEST(RefinedMesh, TheSchemeFileSaysWhetherTheAamMeshIsRefined)
{
    const Frontal f;
    const LandmarkScheme cootes = load_scheme("cootes58");
    const LandmarkScheme ibug = load_scheme("ibug68");
    ASSERT_TRUE(cootes.refine_aam_mesh);
    ASSERT_FALSE(ibug.refine_aam_mesh);
    const RefinedMesh refined = mesh_for_scheme(f.model.vertex_count(), f.model.triangles, f.frontal, cootes);
    EXPECT_EQ(refined.added.size(),
              refine_for_scheme(f.model.vertex_count(), f.model.triangles, f.frontal, cootes).added.size());
    EXPECT_GT(refined.added.size(), 10u);
    const RefinedMesh plain = mesh_for_scheme(f.model.vertex_count(), f.model.triangles, f.frontal, ibug);
    EXPECT_TRUE(plain.added.empty());
    EXPECT_EQ(plain.vertex_count(), 113);
    EXPECT_EQ(plain.triangles, f.model.triangles);
    EXPECT_EQ(plain.checked, f.frontal);
    ASSERT_EQ(plain.scheme.points.size(), ibug.points.size());
    for (std::size_t l = 0; l < ibug.points.size(); ++l)
    {
        EXPECT_EQ(plain.scheme.points[l].has_value(), ibug.points[l].has_value()) << "landmark " << l;
    }
}

class RefinedMeshScheme : public testing::TestWithParam<const char*>
{
};

TEST_P(RefinedMeshScheme, EveryLandmarkHasItsOwnVertexWhereTheSchemeSaysItIs)
{
    const Frontal f;
    const LandmarkScheme scheme = load_scheme(GetParam());
    const RefinedMesh mesh = refine_for_scheme(f.model.vertex_count(), f.model.triangles, f.frontal, scheme);
    EXPECT_EQ(mesh.base_vertex_count, 113);
    EXPECT_GT(mesh.added.size(), 10u);
    const Eigen::Matrix2Xf extended = mesh.extend(f.shape);
    ASSERT_EQ(extended.cols(), mesh.vertex_count());
    EXPECT_EQ((extended.leftCols(113) - f.shape).norm(), 0.0f);
    std::set<int> vertices;
    const RefinedMeshOptions defaults;
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        const auto& original = scheme.points[static_cast<std::size_t>(l)];
        const auto& refined = mesh.scheme.points[static_cast<std::size_t>(l)];
        ASSERT_EQ(original.has_value(), refined.has_value()) << l;
        if (!refined)
        {
            continue;
        }
        ASSERT_EQ(refined->count, 1) << "landmark " << l;
        vertices.insert(refined->vertices[0]);
        const float moved = (refined->on(extended) - original->on(f.shape)).norm();
        if (original->count == 2)
        {
            // Snapped onto an edge end: no further than the snap fraction of the edge.
            const float edge =
                (f.shape.col(original->vertices[0]) - f.shape.col(original->vertices[1])).norm();
            EXPECT_LE(moved, std::max(defaults.snap_fraction, defaults.merge_fraction) * edge + 1e-3f) << l;
        }
        else
        {
            EXPECT_EQ(moved, 0.0f) << l;
        }
    }
    int mapped = 0;
    for (const auto& p : scheme.points)
    {
        mapped += p ? 1 : 0;
    }
    EXPECT_EQ(static_cast<int>(vertices.size()), mapped) << "two landmarks share a vertex";
}

TEST_P(RefinedMeshScheme, SplitTrianglesTileTheSameAreaWithTheSameOrientation)
{
    const Frontal f;
    const RefinedMesh mesh =
        refine_for_scheme(f.model.vertex_count(), f.model.triangles, f.frontal, load_scheme(GetParam()));
    const Eigen::Matrix2Xf extended = mesh.extend(f.shape);
    const auto total = [](const Eigen::Matrix2Xf& s, const std::vector<std::array<int, 3>>& tris)
    {
        double positive = 0, negative = 0;
        for (const auto& t : tris)
        {
            (signed_area(s, t) > 0 ? positive : negative) += signed_area(s, t);
        }
        return std::pair{positive, negative};
    };
    const auto [before_pos, before_neg] = total(f.shape, f.frontal);
    const auto [after_pos, after_neg] = total(extended, mesh.checked);
    EXPECT_NEAR(after_pos, before_pos, 1e-3 * before_pos);
    EXPECT_NEAR(after_neg, before_neg, 1e-3 * std::abs(before_neg));
    EXPECT_GT(mesh.checked.size(), f.frontal.size());
    EXPECT_GT(mesh.triangles.size(), f.model.triangles.size());
    for (const auto& t : mesh.checked)
    {
        EXPECT_GT(std::abs(signed_area(extended, t)), 1e-4) << t[0] << " " << t[1] << " " << t[2];
    }
}

INSTANTIATE_TEST_SUITE_P(Schemes, RefinedMeshScheme, testing::Values("cootes58", "ibug68"));

TEST(RefinedMesh, AddedVerticesMoveWithCandidesUnits)
{
    const Frontal f;
    const RefinedMesh mesh =
        refine_for_scheme(f.model.vertex_count(), f.model.triangles, f.frontal, load_scheme("cootes58"));
    const Model extended = extend_model(f.model, mesh.added);
    ASSERT_EQ(extended.vertex_count(), mesh.vertex_count());
    const int jaw = *f.model.find_animation_unit("AUV11");
    // Neutral plus a unit's displacement, on Candide and on the extended model.
    const auto deformed = [jaw](const Model& m)
    {
        Eigen::Matrix3Xf v = m.vertices;
        const Unit& u = m.animation_units[static_cast<std::size_t>(jaw)];
        for (std::size_t r = 0; r < u.vertices.size(); ++r)
        {
            v.col(u.vertices[r]) += u.displacements.col(static_cast<Eigen::Index>(r));
        }
        return v;
    };
    const Eigen::Matrix3Xf base = deformed(f.model), refined = deformed(extended);
    EXPECT_LT((refined.leftCols(113) - base).cwiseAbs().maxCoeff(), 1e-6f);
    for (std::size_t i = 0; i < mesh.added.size(); ++i)
    {
        const EdgeVertex& e = mesh.added[i];
        const Eigen::Vector3f expected = (1 - e.t) * base.col(e.a) + e.t * base.col(e.b);
        EXPECT_LT((refined.col(113 + static_cast<Eigen::Index>(i)) - expected).norm(), 1e-5f) << i;
    }
}

TEST(RefinedMesh, BadInputIsRefused)
{
    const Frontal f;
    const LandmarkScheme scheme = load_scheme("cootes58");
    std::vector<std::array<int, 3>> bad = f.model.triangles;
    bad.push_back({0, 1, 500});
    EXPECT_THROW((void)refine_for_scheme(f.model.vertex_count(), bad, f.frontal, scheme), Error);
    EXPECT_THROW((void)refine_for_scheme(50, f.model.triangles, f.frontal, scheme), Error);
    EXPECT_THROW((void)extend_shape(Eigen::Matrix2Xf::Zero(2, 10), 113, {}), Error);
    const std::vector<EdgeVertex> out_of_range{{0, 200, 0.5f}};
    EXPECT_THROW((void)extend_model(f.model, out_of_range), Error);
}

} // namespace
} // namespace facedrive::candide
