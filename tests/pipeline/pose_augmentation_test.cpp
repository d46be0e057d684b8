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
}

TEST(PoseAugmentation, BadEntriesAreErrorsNamingTheFile)
{
    for (const char* text : {R"({})", R"({"pitch_yaw_deg": []})", R"({"pitch_yaw_deg": [[1, 2, 3]]})",
                             R"({"pitch_yaw_deg": [[0, "yaw"]]})", R"({"pitch_yaw_deg": [[0, 120]]})"})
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
