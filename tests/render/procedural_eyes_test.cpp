#include "afm/synthetic.hpp"
#include "render/procedural_eyes.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

using namespace facedrive;
using namespace facedrive::render;

namespace
{
// The texture's colour at the uv of a direction at `theta_deg` from the eye's axis (azimuth `phi_deg`).
cv::Vec3b colour_at(const cv::Mat& texture, double theta_deg, double phi_deg)
{
    const double t = theta_deg * std::numbers::pi / 180, p = phi_deg * std::numbers::pi / 180;
    const Eigen::Vector2f uv = eye_uv(Eigen::Vector3f(static_cast<float>(std::sin(t) * std::cos(p)),
                                                      static_cast<float>(std::sin(t) * std::sin(p)),
                                                      static_cast<float>(std::cos(t))));
    const int x = std::clamp(static_cast<int>(uv.x() * texture.cols), 0, texture.cols - 1);
    const int y = std::clamp(static_cast<int>((1.0f - uv.y()) * texture.rows), 0, texture.rows - 1);
    return texture.at<cv::Vec3b>(y, x);
}
int brightness(const cv::Vec3b& c)
{
    return (c[0] + c[1] + c[2]) / 3;
}
} // namespace

TEST(ProceduralEyes, PupilIrisAndScleraLieAtTheirAnglesFromTheAxis)
{
    const ProceduralEyeOptions options;
    const cv::Mat texture = make_eye_texture(options);
    const double iris = options.iris_angle_deg, pupil = iris * options.pupil_fraction;
    for (const double phi : {0.0, 90.0, 200.0, 300.0})
    {
        EXPECT_LT(brightness(colour_at(texture, 0.3 * pupil, phi)), 30) << "pupil, phi " << phi;
        const int in_iris = brightness(colour_at(texture, 0.5 * (pupil + iris), phi));
        EXPECT_GT(in_iris, 40) << "iris";
        EXPECT_LT(in_iris, 140) << "iris";
        EXPECT_GT(brightness(colour_at(texture, iris + 8, phi)), 200) << "sclera";
    }
    EXPECT_EQ(eye_uv(Eigen::Vector3f(0, 0, 2)), Eigen::Vector2f(0.5f, 0.5f)) << "the axis is the centre";
    EXPECT_NEAR(eye_uv(Eigen::Vector3f(1, 0, 0)).x(), 0.75f, 1e-6f) << "90 degrees: halfway to the rim";
}

TEST(ProceduralEyes, AddedOnlyToRiggedHeadsWithoutTexture)
{
    afm::SyntheticModelOptions plain;
    plain.with_texture = false;
    afm::FaceModel model = afm::make_synthetic_face_model(plain);
    ASSERT_TRUE(add_procedural_eyes(model));
    ASSERT_FALSE(model.eye_texture.empty());
    EXPECT_FALSE(cv::imdecode(model.eye_texture, cv::IMREAD_COLOR).empty());
    for (const auto v : model.left_eye.vertices)
    {
        EXPECT_TRUE(model.neutral.uvs.col(v).isApprox(
            eye_uv(model.neutral.positions.col(v) - model.left_eye.centre)));
    }
    EXPECT_FALSE(add_procedural_eyes(model)) << "once";

    afm::FaceModel textured = afm::make_synthetic_face_model();
    EXPECT_FALSE(add_procedural_eyes(textured)) << "a head with a texture keeps its own eyes";
    EXPECT_TRUE(textured.eye_texture.empty());
}
