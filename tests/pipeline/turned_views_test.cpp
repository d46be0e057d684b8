#include "pipeline/turned_views.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace facedrive;

namespace
{

// A square face of two triangles around the origin (100, 80) in the image, the nose vertex 4 in the
// middle standing out toward the camera: four triangles, counter-clockwise in a y-up frame.
struct Pyramid
{
    Eigen::Matrix2Xf shape{2, 5};
    Eigen::VectorXf depth{5};
    std::vector<aam::Triangle> triangles{{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
    Eigen::Matrix2Xf reference{2, 5}; // y up
    candide::Pose pose;

    Pyramid()
    {
        // Image points (y down): corners clockwise on screen = counter-clockwise with y up.
        shape << 70, 130, 130, 70, 100, //
            110, 110, 50, 50, 80;
        depth << 0, 0, 0, 0, 20;
        reference << -1, 1, 1, -1, 0, //
            -1, -1, 1, 1, 0;
        pose.translation_px = Eigen::Vector2d(100, 80);
        pose.scale_px = 30;
    }
};

cv::Mat textured_image()
{
    cv::Mat image(160, 200, CV_8UC1);
    for (int y = 0; y < image.rows; ++y)
    {
        for (int x = 0; x < image.cols; ++x)
        {
            image.at<uchar>(y, x) = static_cast<uchar>((x * 7 + y * 3) % 256);
        }
    }
    return image;
}

} // namespace

TEST(TurnedViews, CameraShapeRoundTripsAndNoTurnIsTheSameView)
{
    const Pyramid p;
    const pipeline::CameraShape seen = pipeline::camera_shape(p.shape, p.depth, p.pose);
    EXPECT_TRUE(pipeline::image_points(seen).isApprox(p.shape, 1e-6f));
    EXPECT_FLOAT_EQ(seen.points(1, 0), -30.0f) << "y is up in the camera frame";
    const pipeline::CameraShape same = pipeline::turn(seen, Eigen::Vector2d::Zero());
    const cv::Mat image = textured_image();
    const cv::Mat view = pipeline::render_turned_view(image, seen, same, p.triangles, p.reference);
    EXPECT_EQ(cv::norm(view, image, cv::NORM_INF), 0.0);
}

TEST(TurnedViews, PositiveYawMovesTheNoseToTheImageRightAndPositivePitchDown)
{
    const Pyramid p;
    const pipeline::CameraShape seen = pipeline::camera_shape(p.shape, p.depth, p.pose);
    const Eigen::Matrix2Xf yawed = pipeline::image_points(pipeline::turn(seen, Eigen::Vector2d(0, 20)));
    const Eigen::Matrix2Xf pitched = pipeline::image_points(pipeline::turn(seen, Eigen::Vector2d(20, 0)));
    // docs/head-pose.md: yaw toward the face's own left moves the nose to the image's right; pitch down
    // moves it down (image y grows).
    EXPECT_NEAR(yawed(0, 4), 100 + 20 * std::sin(20 * M_PI / 180), 1e-3);
    EXPECT_NEAR(pitched(1, 4), 80 + 20 * std::sin(20 * M_PI / 180), 1e-3);
    EXPECT_NEAR(yawed(1, 4), 80, 1e-3);
}

TEST(TurnedViews, TheNearerSurfaceHidesTheFarOneAndBackFacesAreLeftOut)
{
    Pyramid p;
    p.depth(4) = 200; // a tall nose: turned by 40 degrees it covers the far side's triangle
    const pipeline::CameraShape seen = pipeline::camera_shape(p.shape, p.depth, p.pose);
    const pipeline::CameraShape turned = pipeline::turn(seen, Eigen::Vector2d(0, 40));
    const Eigen::Matrix2Xf dst = pipeline::image_points(turned);
    // Each source triangle painted its own grey: the view shows which triangle each pixel came from.
    cv::Mat image(160, 400, CV_8UC1, cv::Scalar(0));
    const std::array<uchar, 4> grey{50, 100, 150, 200};
    for (std::size_t t = 0; t < p.triangles.size(); ++t)
    {
        std::vector<cv::Point> corners;
        for (int v : p.triangles[t])
        {
            corners.emplace_back(cvRound(p.shape(0, v)), cvRound(p.shape(1, v)));
        }
        cv::fillConvexPoly(image, corners, cv::Scalar(grey[t]));
    }
    const cv::Mat view = pipeline::render_turned_view(image, seen, turned, p.triangles, p.reference);
    // The nose moved far right: the left triangle (3, 0, 4) is stretched across the middle and the right
    // one (1, 2, 4) is folded behind, so (borders aside) no pixel it did not already cover shows its grey.
    EXPECT_GT(dst(0, 4), 130.0f);
    int right_grey = 0;
    int left_grey = 0;
    for (int y = 0; y < view.rows; ++y)
    {
        for (int x = 0; x < view.cols; ++x)
        {
            right_grey += view.at<uchar>(y, x) == grey[1] && image.at<uchar>(y, x) != grey[1];
            left_grey += view.at<uchar>(y, x) == grey[3];
        }
    }
    // Drawn, the folded triangle would cover about 3,000 pixels; a bilinear blend of two other triangles'
    // greys at a border may hit its grey on a pixel or two.
    EXPECT_LE(right_grey, 3) << "the folded right triangle is not drawn";
    EXPECT_GT(left_grey, 1000) << "the left triangle, facing the camera, is stretched over the middle";
}

TEST(TurnedViews, TheNearerSurfaceIsDrawnWhateverTheTriangleOrder)
{
    // Two triangles seen apart in the frame (a dark one left, a bright one right) that the target view puts
    // on the same pixels, the bright one nearer the camera.
    cv::Mat image(100, 200, CV_8UC1, cv::Scalar(0));
    cv::rectangle(image, cv::Rect(0, 0, 100, 100), cv::Scalar(60), cv::FILLED);
    cv::rectangle(image, cv::Rect(100, 0, 100, 100), cv::Scalar(220), cv::FILLED);
    pipeline::CameraShape from;
    from.origin_px = Eigen::Vector2f(100, 50);
    from.points.resize(3, 6);
    from.points << -90, -10, -50, 10, 90, 50, //
        -40, -40, 40, -40, -40, 40,           //
        0, 0, 0, 10, 10, 10;
    pipeline::CameraShape to = from;
    to.points.block(0, 0, 2, 3) = to.points.block(0, 3, 2, 3);
    const Eigen::Matrix2Xf reference = from.points.topRows<2>();
    for (const std::vector<aam::Triangle>& order :
         {std::vector<aam::Triangle>{{0, 1, 2}, {3, 4, 5}}, std::vector<aam::Triangle>{{3, 4, 5}, {0, 1, 2}}})
    {
        const cv::Mat view = pipeline::render_turned_view(image, from, to, order, reference);
        const Eigen::Matrix2Xf dst = pipeline::image_points(to);
        const Eigen::Vector2f centre = (dst.col(3) + dst.col(4) + dst.col(5)) / 3;
        EXPECT_EQ(view.at<uchar>(cvRound(centre.y()), cvRound(centre.x())), 220);
        to.points(2, 0) = to.points(2, 1) = to.points(2, 2) = 20; // now the dark one is nearer
        const cv::Mat dark = pipeline::render_turned_view(image, from, to, order, reference);
        EXPECT_EQ(dark.at<uchar>(cvRound(centre.y()), cvRound(centre.x())), 60);
        to.points(2, 0) = to.points(2, 1) = to.points(2, 2) = 0;
    }
}
