#include "core/assets.hpp"
#include "core/error.hpp"
#include "detect/detect.hpp"

#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <optional>

namespace facedrive::detect
{
namespace
{

std::filesystem::path temp_file(const std::string& name)
{
    return std::filesystem::temp_directory_path() /
           ("facedrive_detect_" + std::to_string(::getpid()) + "_" + name);
}

void write_text(const std::filesystem::path& path, const std::string& text)
{
    std::ofstream(path) << text;
}

std::string error_message(const std::function<void()>& action)
{
    try
    {
        action();
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

TEST(PtsFile, RoundTrip)
{
    Eigen::Matrix2Xf points(2, 3);
    points << 1.5f, 2.25f, 300.125f, 4.f, 5.5f, 6.75f;
    const auto path = temp_file("round.pts");
    write_pts(path, points);
    const Eigen::Matrix2Xf back = read_pts(path);
    EXPECT_EQ(back, points);
    std::filesystem::remove(path);
}

TEST(PtsFile, BadFilesNameTheLine)
{
    const auto path = temp_file("bad.pts");
    write_text(path, "version: 1\nn_points: 2\n{\n1 2\nthree 4\n}\n");
    EXPECT_NE(error_message([&] { (void)read_pts(path); }).find(":5:"), std::string::npos);
    write_text(path, "version: 1\nn_points: 3\n{\n1 2\n3 4\n}\n");
    EXPECT_NE(error_message([&] { (void)read_pts(path); }).find("n_points says 3"), std::string::npos);
    write_text(path, "version: 1\nn_points: 1\n{\n1 2\n");
    EXPECT_NE(error_message([&] { (void)read_pts(path); }).find("missing closing"), std::string::npos);
    std::filesystem::remove(path);
    EXPECT_NE(error_message([&] { (void)read_pts(path); }).find("cannot open"), std::string::npos);
}

TEST(Detect, MissingModelsNameThePathAndPackage)
{
    const std::string face = error_message([] { FaceDetector detector("/nonexistent/cascade.xml"); });
    EXPECT_NE(face.find("/nonexistent/cascade.xml"), std::string::npos);
    EXPECT_NE(face.find("opencv-data"), std::string::npos);
    const std::string marks = error_message([] { LandmarkDetector detector("/nonexistent/model.dat"); });
    EXPECT_NE(marks.find("/nonexistent/model.dat"), std::string::npos);
    EXPECT_NE(marks.find("libdlib-data"), std::string::npos);
}

TEST(Detect, InvalidModelFilesAreRejected)
{
    const auto path = temp_file("garbage.dat");
    write_text(path, "not a model");
    EXPECT_THROW(FaceDetector{path}, Error);
    EXPECT_THROW(LandmarkDetector{path}, Error);
    std::filesystem::remove(path);
}

TEST(Detect, BlankImageHasNoFace)
{
    const FaceDetector detector;
    const cv::Mat blank(240, 320, CV_8UC1, cv::Scalar(128));
    EXPECT_TRUE(detector.detect(blank).empty());
}

// Real faces of people in the iBUG-300W markup: detection finds the annotated face on takeo.ppm; on
// einstein.jpg and breakingbad.jpg the annotated faces are turned (3/4 view) and the frontal cascade misses
// them (on breakingbad it finds the other, frontal man), so there the box is the square around the ground
// truth. dlib's landmarks must agree with the ground truth (error printed, normalised by the outer-eye
// distance).
TEST(DetectIntegration, OthersFacesAndLandmarks)
{
    const FaceDetector faces;
    const LandmarkDetector marks;
    ASSERT_EQ(marks.point_count(), 68);
    struct Case
    {
        const char* name;
        bool detectable;
    };
    for (const Case& c :
         {Case{"takeo.ppm", true}, Case{"einstein.jpg", false}, Case{"breakingbad.jpg", false}})
    {
        const auto image_path = asset_path(std::string("faces/others/") + c.name);
        const cv::Mat gray = cv::imread(image_path.string(), cv::IMREAD_GRAYSCALE);
        ASSERT_FALSE(gray.empty()) << image_path;
        const Eigen::Matrix2Xf truth = read_pts(std::filesystem::path(image_path).replace_extension(".pts"));
        ASSERT_EQ(truth.cols(), 68);
        const Eigen::Vector2f centre = truth.rowwise().mean();
        const cv::Point centre_px(static_cast<int>(centre.x()), static_cast<int>(centre.y()));

        const auto boxes = faces.detect(gray);
        for (std::size_t i = 1; i < boxes.size(); ++i)
        {
            EXPECT_GE(boxes[i - 1].area(), boxes[i].area());
        }
        std::optional<cv::Rect> box;
        for (const cv::Rect& candidate : boxes)
        {
            if (!box && candidate.contains(centre_px))
            {
                box = candidate;
            }
        }
        EXPECT_EQ(box.has_value(), c.detectable) << c.name;
        if (box)
        {
            const auto near = faces.detect_near(gray, *box);
            ASSERT_FALSE(near.empty()) << c.name;
            EXPECT_GT((near.front() & *box).area(), box->area() / 2) << c.name;
        }
        else
        {
            const Eigen::Vector2f lo = truth.rowwise().minCoeff();
            const Eigen::Vector2f hi = truth.rowwise().maxCoeff();
            const float side = (hi - lo).maxCoeff();
            box = cv::Rect(static_cast<int>(centre.x() - side / 2), static_cast<int>(centre.y() - side / 2),
                           static_cast<int>(side), static_cast<int>(side));
        }

        const Eigen::Matrix2Xf points = marks.landmarks(gray, *box);
        ASSERT_EQ(points.cols(), 68);
        const float eye_px = (truth.col(36) - truth.col(45)).norm();
        const float mean_err_px = (points - truth).colwise().norm().mean();
        const float nme = mean_err_px / eye_px;
        std::cout << "[dlib] " << c.name << ": box " << box->width << "x" << box->height
                  << (c.detectable ? " (Viola-Jones)" : " (from ground truth)") << ", mean error "
                  << mean_err_px << " px = " << 100.f * nme << "% of outer-eye distance " << eye_px
                  << " px\n";
        EXPECT_LT(nme, c.detectable ? 0.08f : 0.15f) << c.name;
    }
}

} // namespace
} // namespace facedrive::detect
