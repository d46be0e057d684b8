// The candide data files: FDP table (validated against mpeg4::find_fdp, FAPUs measurable on the neutral
// shape), the landmark schemes (load, counts, every point mapped), the PTS reader and frontal triangles,
// and the face-depth figure (data/candide/face_depth.json) with Candide-3 deepened by it.
#include "candide/face_depth.hpp"
#include "candide/fdp_map.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/visibility.hpp"
#include "core/error.hpp"
#include "mpeg4/fapu.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <gtest/gtest.h>
#include <tuple>

namespace facedrive::candide
{
namespace
{

std::filesystem::path write_temp(const std::string& name, const std::string& text)
{
    const auto path = std::filesystem::temp_directory_path() / ("facedrive_candide_" + name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

TEST(CandideFdpMapIntegration, LoadsAndGivesFeaturePoints)
{
    const Model model = load_default_model();
    const FdpMap map = load_default_fdp_map();
    EXPECT_GE(map.points().size(), 60u);
    // Left points (odd index in most groups) are on the face's left, x > 0.
    EXPECT_GT(map.position_3d("8.3", model.vertices)->x(), 0.2f);
    EXPECT_LT(map.position_3d("8.4", model.vertices)->x(), -0.2f);
    const Eigen::Vector3f pupil = *map.position_3d("3.5", model.vertices);
    EXPECT_NEAR(pupil.x(), 0.3065f, 1e-4f);
    EXPECT_NEAR(pupil.y(), 0.1575f, 1e-4f);
    EXPECT_FALSE(map.position_3d("6.1", model.vertices)); // tongue: not in Candide
    const Eigen::Matrix2Xf flat = model.vertices.topRows<2>();
    EXPECT_NEAR(map.position_2d("2.1", flat)->y(), model.vertices(1, 10), 1e-6f);

    const mpeg4::FapuSet fapu = mpeg4::measure_fapu(map.positions(model.vertices));
    EXPECT_NEAR(fapu.es0, 0.613, 1e-3);  // pupil to pupil
    EXPECT_NEAR(fapu.mw0, 0.492, 1e-3);  // 31.x - 64.x
    EXPECT_NEAR(fapu.mns0, 0.196, 1e-3); // 6.y - 87.y
    EXPECT_GT(fapu.irisd0, 0.05);
    EXPECT_GT(fapu.ens0, 0.3);
}

TEST(CandideFdpMap, RejectsUnknownFeaturePointsAndBadVertices)
{
    auto bad_name = write_temp("fdp_bad_name.json", R"({"points": [{"fdp": "12.1", "vertex": 3}]})");
    EXPECT_THROW((void)load_fdp_map(bad_name), Error);
    auto bad_vertex = write_temp("fdp_bad_vertex.json", R"({"points": [{"fdp": "2.1", "vertex": 300}]})");
    try
    {
        (void)load_fdp_map(bad_vertex);
        ADD_FAILURE();
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("entry 0"), std::string::npos) << e.what();
    }
    auto twice = write_temp("fdp_twice.json",
                            R"({"points": [{"fdp": "2.1", "vertex": 10}, {"fdp": "2.1", "vertex": 9}]})");
    EXPECT_THROW((void)load_fdp_map(twice), Error);
    auto weights = write_temp("fdp_weights.json",
                              R"({"points": [{"fdp": "2.1", "vertices": [9, 10], "weights": [0.5, 0.6]}]})");
    EXPECT_THROW((void)load_fdp_map(weights), Error);
}

TEST(CandideLandmarkScheme, LoadsBothSchemes)
{
    for (const auto& [name, count] : {std::pair{"ibug68", 68}, std::pair{"cootes58", 58}})
    {
        const LandmarkScheme s = load_scheme(name);
        EXPECT_EQ(s.name, name);
        ASSERT_EQ(s.landmark_count, count);
        ASSERT_EQ(static_cast<int>(s.points.size()), count);
        for (int i = 0; i < count; ++i)
        {
            ASSERT_TRUE(s.points[static_cast<std::size_t>(i)]) << name << " landmark " << i;
            EXPECT_FALSE(s.notes[static_cast<std::size_t>(i)].empty());
        }
    }
    EXPECT_THROW((void)load_scheme("helen194"), Error);
    // Spot checks of the mapping: eye corners and mouth corners are the FDP vertices.
    const LandmarkScheme ibug = load_scheme("ibug68");
    EXPECT_EQ(ibug.points[36]->vertices[0], 53); // 3.12, outer corner of the face's right eye
    EXPECT_EQ(ibug.points[45]->vertices[0], 20); // 3.7
    EXPECT_EQ(ibug.points[48]->vertices[0], 64); // 8.4
    EXPECT_EQ(ibug.points[54]->vertices[0], 31); // 8.3
    // Groups tile each scheme in order; errors are normalised by the outer eye corners.
    for (const auto& [name, a, b] : {std::tuple{"ibug68", 36, 45}, std::tuple{"cootes58", 10, 22}})
    {
        const LandmarkScheme s = load_scheme(name);
        ASSERT_EQ(s.groups.size(), 5u) << name;
        std::vector<int> covered(static_cast<std::size_t>(s.landmark_count), 0);
        for (const auto& g : s.groups)
        {
            for (int l = g.first; l <= g.last; ++l)
            {
                ++covered[static_cast<std::size_t>(l)];
            }
        }
        EXPECT_EQ(std::count(covered.begin(), covered.end(), 1), s.landmark_count) << name;
        EXPECT_EQ(s.normaliser[0], a);
        EXPECT_EQ(s.normaliser[1], b);
    }
}

TEST(CandideLandmarkScheme, RejectsBadSchemes)
{
    auto dup = write_temp("scheme_dup.json", R"({"scheme": "x", "landmark_count": 2, "landmarks": [
        {"index": 0, "vertex": 1}, {"index": 0, "vertex": 2}]})");
    EXPECT_THROW((void)load_scheme_file(dup), Error);
    auto range = write_temp("scheme_range.json", R"({"scheme": "x", "landmark_count": 2, "landmarks": [
        {"index": 2, "vertex": 1}]})");
    EXPECT_THROW((void)load_scheme_file(range), Error);
    auto json = write_temp("scheme_json.json", R"({"scheme": "x", )");
    EXPECT_THROW((void)load_scheme_file(json), Error);
    auto group = write_temp("scheme_group.json", R"({"scheme": "x", "landmark_count": 2, "groups": [
        {"name": "g", "first": 1, "last": 2}], "landmarks": [{"index": 0, "vertex": 1}]})");
    EXPECT_THROW((void)load_scheme_file(group), Error);
    auto normaliser = write_temp("scheme_norm.json", R"({"scheme": "x", "landmark_count": 2,
        "normaliser": [1, 1], "landmarks": [{"index": 0, "vertex": 1}]})");
    EXPECT_THROW((void)load_scheme_file(normaliser), Error);
}

TEST(CandidePts, ReadsAndRejects)
{
    const auto ok = write_temp("ok.pts", "version: 1\r\nn_points:  2\r\n{\r\n1.5 2\r\n3 4.25\r\n}\r\n");
    const Eigen::Matrix2Xf p = read_pts(ok);
    ASSERT_EQ(p.cols(), 2);
    EXPECT_FLOAT_EQ(p(0, 0), 1.5f);
    EXPECT_FLOAT_EQ(p(1, 1), 4.25f);
    const auto expect_error_at =
        [](const std::string& name, const std::string& text, const std::string& where)
    {
        try
        {
            (void)read_pts(write_temp(name, text));
            ADD_FAILURE() << name << " was accepted";
        }
        catch (const Error& e)
        {
            EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
        }
    };
    expect_error_at("short.pts", "version: 1\nn_points: 3\n{\n1 2\n3 4\n}\n", "3 but 2");
    expect_error_at("bad.pts", "version: 1\nn_points: 2\n{\n1 2\n3 x\n}\n", "bad.pts:5:");
    expect_error_at("open.pts", "version: 1\nn_points: 1\n{\n1 2\n", "closing");
    expect_error_at("header.pts", "n_points: 1\nfoo\n{\n1 2\n}\n", "header.pts:2:");
}

TEST(CandideVisibilityIntegration, FrontalTriangles)
{
    const Model model = load_default_model();
    const auto frontal = frontal_triangles(model);
    EXPECT_GT(frontal.size(), 100u);
    EXPECT_LT(frontal.size(), model.triangles.size());
    const Eigen::Matrix3Xd g = model.vertices.cast<double>();
    const auto oriented = consistently_oriented_triangles(model);
    for (const int t : frontal)
    {
        const auto& tri = oriented[static_cast<std::size_t>(t)];
        const Eigen::Vector3d n = (g.col(tri[1]) - g.col(tri[0])).cross(g.col(tri[2]) - g.col(tri[0]));
        EXPECT_GT(n.z(), 0.0) << "triangle " << t;
    }
    // Frontal triangles do not overlap in projection: their projected areas add up to the area of the
    // union, measured here by sampling a grid.
    double area_sum = 0;
    for (const int t : frontal)
    {
        const auto& tri = oriented[static_cast<std::size_t>(t)];
        const Eigen::Vector2d a = g.col(tri[0]).head<2>(), b = g.col(tri[1]).head<2>(),
                              c = g.col(tri[2]).head<2>();
        area_sum += 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    }
    int covered = 0, multiply = 0;
    const double step = 0.01;
    for (double x = -1; x <= 1; x += step)
    {
        for (double y = -1; y <= 1.2; y += step)
        {
            int hits = 0;
            for (const int t : frontal)
            {
                const auto& tri = oriented[static_cast<std::size_t>(t)];
                const Eigen::Vector2d p(x, y);
                bool inside = true;
                for (int e = 0; e < 3 && inside; ++e)
                {
                    const Eigen::Vector2d a = g.col(tri[static_cast<std::size_t>(e)]).head<2>();
                    const Eigen::Vector2d b = g.col(tri[static_cast<std::size_t>((e + 1) % 3)]).head<2>();
                    inside = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x() >= 0;
                }
                hits += inside ? 1 : 0;
            }
            covered += hits > 0 ? 1 : 0;
            multiply += hits > 1 ? 1 : 0;
        }
    }
    EXPECT_LT(multiply, covered / 100) << "frontal triangles overlap in the frontal view";
    EXPECT_NEAR(covered * step * step, area_sum, 0.03 * area_sum);
}

// Both scanned heads are deeper than Candide-3 (docs/pose-benchmark.md): the shipped factor says so.
TEST(FaceDepth, ShippedFactorIsDeeperThanCandide)
{
    const double scale = load_face_depth_scale();
    EXPECT_GT(scale, 1.2);
    EXPECT_LT(scale, 2.5);
}

TEST(FaceDepth, ReadsAGivenFileAndBadOrMissingValuesNameTheFile)
{
    EXPECT_DOUBLE_EQ(load_face_depth_scale(write_temp("face_depth_good.json", R"({"depth_scale": 1.4})")),
                     1.4);
    for (const char* text : {R"({})", R"({"depth_scale": 0.1})", R"({"depth_scale": "deep"})"})
    {
        const auto file = write_temp("face_depth_bad.json", text);
        try
        {
            (void)load_face_depth_scale(file);
            ADD_FAILURE() << "accepted " << text;
        }
        catch (const Error& e)
        {
            EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("depth_scale"), std::string::npos) << e.what();
        }
        std::filesystem::remove(file);
    }
}

TEST(FaceDepth, DeepenedScalesTheFacesDepthButNotItsExpressions)
{
    const Model model = load_default_model();
    const Model deep = deepened(model, 1.5);
    EXPECT_TRUE(deep.vertices.topRows<2>().isApprox(model.vertices.topRows<2>()));
    EXPECT_TRUE(deep.vertices.row(2).isApprox(1.5f * model.vertices.row(2)));
    ASSERT_FALSE(model.shape_units.empty());
    for (std::size_t u = 0; u < model.shape_units.size(); ++u)
    {
        EXPECT_TRUE(deep.shape_units[u].displacements.row(2).isApprox(
            1.5f * model.shape_units[u].displacements.row(2)));
    }
    ASSERT_FALSE(model.animation_units.empty());
    EXPECT_TRUE(deep.animation_units[0].displacements.isApprox(model.animation_units[0].displacements));
}

} // namespace
} // namespace facedrive::candide
