#include "track/points_jsonl.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace facedrive;
using namespace facedrive::track;

namespace
{
TrackedFrame tracked_frame(int vertices)
{
    TrackedFrame t;
    t.status = FrameStatus::Tracked;
    t.quality = 0.875;
    t.shape.resize(2, vertices);
    for (int i = 0; i < vertices; ++i)
    {
        t.shape.col(i) = Eigen::Vector2f(10.0f + i, 20.25f + 2 * i);
    }
    return t;
}
} // namespace

TEST(PointsJsonl, TrackedLineHasAllFieldsInPixels)
{
    std::map<std::string, candide::SurfacePoint> points;
    points["2.1"] = candide::SurfacePoint::vertex(3);
    candide::SurfacePoint mid;
    mid.vertices = {0, 2, 0, 0};
    mid.weights = {0.5f, 0.5f, 0, 0};
    mid.count = 2;
    points["8.1"] = mid;
    points["9.9"] = candide::SurfacePoint::vertex(500); // beyond the shape: left out
    const candide::FdpMap fdp(points);

    Frame frame;
    frame.index = 7;
    frame.time_s = 0.28;
    std::string line;
    append_points_line(line, frame, tracked_frame(4), &fdp);
    ASSERT_EQ(line.back(), '\n');
    EXPECT_EQ(line.find('\n'), line.size() - 1) << "one line per frame";
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"], 7);
    EXPECT_TRUE(j["source"].is_null());
    EXPECT_DOUBLE_EQ(j["time"].get<double>(), 0.28);
    EXPECT_EQ(j["status"], "tracked");
    EXPECT_DOUBLE_EQ(j["quality"].get<double>(), 0.875);
    ASSERT_EQ(j["vertices"].size(), 4u);
    EXPECT_DOUBLE_EQ(j["vertices"][3][0].get<double>(), 13.0);
    EXPECT_DOUBLE_EQ(j["vertices"][3][1].get<double>(), 26.25);
    EXPECT_DOUBLE_EQ(j["fdp"]["2.1"][0].get<double>(), 13.0);
    EXPECT_DOUBLE_EQ(j["fdp"]["8.1"][0].get<double>(), 11.0);
    EXPECT_DOUBLE_EQ(j["fdp"]["8.1"][1].get<double>(), 22.25);
    EXPECT_FALSE(j["fdp"].contains("9.9"));
}

TEST(PointsJsonl, LostFrameHasNoShapeAndStillNamesEscaped)
{
    Frame frame;
    frame.index = 2;
    frame.source = "a \"quoted\"\\name.png";
    TrackedFrame lost;
    lost.status = FrameStatus::Lost;
    lost.quality = 0.125;
    lost.shape.resize(2, 0);
    std::string line;
    append_points_line(line, frame, lost, nullptr);
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["source"], "a \"quoted\"\\name.png");
    EXPECT_TRUE(j["time"].is_null());
    EXPECT_EQ(j["status"], "lost");
    EXPECT_TRUE(j["vertices"].is_null());
    EXPECT_TRUE(j["fdp"].is_null());
}

TEST(PointsJsonl, WriterIsAtomic)
{
    const auto dir = std::filesystem::temp_directory_path() / "facedrive_track_points";
    std::filesystem::remove_all(dir);
    const auto target = dir / "out.jsonl";
    Frame frame;
    {
        PointsWriter writer(target, nullptr);
        writer.write(frame, tracked_frame(2));
        EXPECT_FALSE(std::filesystem::exists(target)) << "nothing appears before commit";
    }
    EXPECT_FALSE(std::filesystem::exists(target)) << "an abandoned writer leaves nothing";
    {
        PointsWriter writer(target, nullptr);
        frame.index = 0;
        writer.write(frame, tracked_frame(2));
        frame.index = 1;
        writer.write(frame, tracked_frame(2));
        writer.commit();
    }
    std::ifstream in(target);
    std::string a, b, c;
    EXPECT_TRUE(std::getline(in, a) && std::getline(in, b));
    EXPECT_FALSE(std::getline(in, c));
    EXPECT_EQ(nlohmann::json::parse(b)["frame"], 1);
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1) << "no temporary files left";
}

TEST(PointsJsonl, IrisesAreWrittenPerEyeAndNullWhenNotFound)
{
    Frame frame;
    frame.index = 3;
    IrisPair irises{};
    irises[0].found = irises[0].open = irises[0].circle_fit = true;
    irises[0].centre_px = Eigen::Vector2f(41.25f, 30.5f);
    irises[0].radius_px = 4.5f;
    irises[0].openness = 0.31f;
    irises[0].contrast = 0.4f;
    std::string line;
    append_points_line(line, frame, tracked_frame(4), nullptr, &irises);
    const auto j = nlohmann::json::parse(line);
    ASSERT_TRUE(j.contains("iris"));
    EXPECT_DOUBLE_EQ(j["iris"]["left"]["centre"][0].get<double>(), 41.25);
    EXPECT_DOUBLE_EQ(j["iris"]["left"]["radius"].get<double>(), 4.5);
    EXPECT_TRUE(j["iris"]["left"]["open"].get<bool>());
    EXPECT_TRUE(j["iris"]["right"].is_null());

    TrackedFrame lost;
    lost.status = FrameStatus::Lost;
    line.clear();
    append_points_line(line, frame, lost, nullptr, &irises);
    EXPECT_TRUE(nlohmann::json::parse(line)["iris"].is_null());
    line.clear();
    append_points_line(line, frame, tracked_frame(4), nullptr);
    EXPECT_FALSE(nlohmann::json::parse(line).contains("iris")) << "no eye stage, no key";
}
