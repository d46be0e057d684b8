#include "aam/shape_model.hpp"
#include "candide/face_depth.hpp"
#include "core/error.hpp"
#include "pipeline/pose_augmentation.hpp"
#include "track/temp_dir.hpp"

#include <fstream>
#include <gtest/gtest.h>

using namespace facedrive;

namespace
{
std::filesystem::path write_file(const std::string& name, const std::string& text)
{
    const auto file = track::test_util::fresh_dir("pose_augmentation") / name;
    std::ofstream(file) << text;
    return file;
}
} // namespace

TEST(PoseAugmentation, DefaultOffsetsComeFromTheDataFileAndSpanBothSides)
{
    const pipeline::PoseAugmentationOptions options = pipeline::load_pose_augmentation_options();
    ASSERT_FALSE(options.pitch_yaw_deg.empty());
    double min_yaw = 0, max_yaw = 0, min_pitch = 0, max_pitch = 0;
    for (const Eigen::Vector2d& offset : options.pitch_yaw_deg)
    {
        min_pitch = std::min(min_pitch, offset.x());
        max_pitch = std::max(max_pitch, offset.x());
        min_yaw = std::min(min_yaw, offset.y());
        max_yaw = std::max(max_yaw, offset.y());
    }
    EXPECT_LT(min_yaw, -20.0);
    EXPECT_GT(max_yaw, 20.0);
    EXPECT_LT(min_pitch, -10.0);
    EXPECT_GT(max_pitch, 10.0);
}

TEST(PoseAugmentation, ReadsAGivenFile)
{
    const auto file = write_file("two.json", R"({"pitch_yaw_deg": [[5, -10], [0, 30]]})");
    const pipeline::PoseAugmentationOptions options = pipeline::load_pose_augmentation_options(file);
    ASSERT_EQ(options.pitch_yaw_deg.size(), 2u);
    EXPECT_EQ(options.pitch_yaw_deg[0], Eigen::Vector2d(5, -10));
    EXPECT_EQ(options.pitch_yaw_deg[1], Eigen::Vector2d(0, 30));
    EXPECT_FALSE(options.shape_variance.has_value()); // absent: the shape model's own threshold
    const auto with_variance =
        write_file("variance.json", R"({"pitch_yaw_deg": [[0, 30]], "shape_variance": 0.9})");
    EXPECT_EQ(pipeline::load_pose_augmentation_options(with_variance).shape_variance, 0.9);
}

// The turns add pose variance, so the shape model keeps more of it than for annotated images (or the
// expression modes fall below the cut: docs/pose-benchmark.md).
TEST(PoseAugmentation, DefaultKeepsMoreShapeVarianceThanTheShapeModelsOwnThreshold)
{
    const pipeline::PoseAugmentationOptions options = pipeline::load_pose_augmentation_options();
    ASSERT_TRUE(options.shape_variance.has_value());
    EXPECT_GT(*options.shape_variance, aam::ShapeModelOptions{}.retained_variance);
    EXPECT_LE(*options.shape_variance, 1.0);
}

TEST(PoseAugmentation, BadEntriesAreErrorsNamingTheFile)
{
    for (const char* text : {R"({})", R"({"pitch_yaw_deg": []})", R"({"pitch_yaw_deg": [[1, 2, 3]]})",
                             R"({"pitch_yaw_deg": [[0, "yaw"]]})", R"({"pitch_yaw_deg": [[0, 120]]})",
                             R"({"pitch_yaw_deg": [[0, 30]], "shape_variance": 1.5})",
                             R"({"pitch_yaw_deg": [[0, 30]], "shape_variance": "all"})"})
    {
        const auto file = write_file("bad.json", text);
        try
        {
            (void)pipeline::load_pose_augmentation_options(file);
            ADD_FAILURE() << "accepted " << text;
        }
        catch (const Error& e)
        {
            EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        }
    }
}

// The turns deepen the fitted face by the face-depth figure first (data/candide/face_depth.json): at yaw
// 30 degrees a vertex standing d in front of the origin moves sideways by s d k sin 30 at depth k.
TEST(PoseAugmentation, TurnsDeepenTheFaceByTheFaceDepthFigure)
{
    EXPECT_DOUBLE_EQ(pipeline::load_pose_augmentation_options().depth_scale,
                     candide::load_face_depth_scale());
    candide::FitResult fit;
    fit.pose.scale_px = 100;
    fit.pose.translation_px = Eigen::Vector2d(320, 240);
    fit.shape_3d = Eigen::Matrix3Xf::Zero(3, 2);
    fit.shape_3d(2, 1) = 0.4f; // a nose tip 0.4 model units in front of the origin
    pipeline::PoseAugmentationOptions options;
    options.pitch_yaw_deg = {Eigen::Vector2d(0, 30)};
    for (const double depth : {1.0, 1.75})
    {
        options.depth_scale = depth;
        const std::vector<Eigen::Matrix2Xf> shapes = pipeline::turned_shapes({fit}, options);
        ASSERT_EQ(shapes.size(), 1u);
        EXPECT_NEAR(shapes[0](0, 0), 320, 1e-4);
        EXPECT_NEAR(shapes[0](0, 1), 320 + 100 * 0.4 * depth * 0.5, 1e-3) << "depth " << depth;
    }
}
