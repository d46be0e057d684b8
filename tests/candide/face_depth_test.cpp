// The face-depth population figure (data/candide/face_depth.json) and Candide-3 deepened by it.
#include "candide/face_depth.hpp"
#include "core/error.hpp"

#include <fstream>
#include <gtest/gtest.h>

namespace facedrive::candide
{
namespace
{

std::filesystem::path write_temp(const std::string& name, const std::string& text)
{
    const auto path = std::filesystem::temp_directory_path() / ("facedrive_face_depth_" + name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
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
    EXPECT_DOUBLE_EQ(load_face_depth_scale(write_temp("good.json", R"({"depth_scale": 1.4})")), 1.4);
    for (const char* text : {R"({})", R"({"depth_scale": 0.1})", R"({"depth_scale": "deep"})"})
    {
        const auto file = write_temp("bad.json", text);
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
