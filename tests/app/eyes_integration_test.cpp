// Eyes end to end on the real ICT head: the player's blender turns the eyeballs by FAPs 23-26, the renderer
// draws the procedural eye texture on them, and the tracker's iris locator finds the iris where the
// geometry says it is (the iris-plane centre projected by the camera, taking the eyeball as a sphere of its
// front radius: within 1.5 px, 3% of the eye width; 1.16 px worst when written), for several known gazes,
// the lashes drawn as the player draws them. Crosses
// modules (afm, render, track), so it lives with the whole-library tests.
#include "afm/blend.hpp"
#include "core/assets.hpp"
#include "head/head_description.hpp"
#include "render/mesh_renderer.hpp"
#include "render/player.hpp"
#include "render/procedural_eyes.hpp"
#include "track/iris_locator.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace facedrive
{
namespace
{

constexpr double degree = std::numbers::pi / 180.0;

afm::EyeRig rig(const head::HeadDescription& description, const head::Mesh& mesh, const char* part)
{
    afm::EyeRig eye;
    eye.vertices = head::part_vertices(description, mesh, part);
    for (const auto v : eye.vertices)
    {
        eye.centre += mesh.positions.col(v);
    }
    eye.centre /= static_cast<float>(eye.vertices.size());
    return eye;
}

TEST(EyesIntegration, IrisIsFoundWhereTheRenderedIctEyesLook)
{
    const auto description = head::load_head_description(data_path("heads/ict.head.json"));
    afm::FaceModel model;
    model.neutral = head::load_head_mesh(description);
    model.hidden_parts = description.hidden_mesh_parts;
    for (const auto& [name, p] : head::fdp_positions(description, model.neutral))
    {
        model.fdp_positions[name] = p.cast<float>();
    }
    model.left_eye = rig(description, model.neutral, "left_eyeball");
    model.right_eye = rig(description, model.neutral, "right_eyeball");
    ASSERT_FALSE(model.left_eye.vertices.empty());
    ASSERT_TRUE(render::add_procedural_eyes(model));

    constexpr int size = 640;
    render::RenderOptions options;
    options.width = options.height = size;
    options.hidden_parts = model.hidden_parts;
    // The lashes as the player draws them (translucent strands, not opaque bands over the lid margins).
    options.strand_parts = description.parts.at("eyelashes").mesh_parts;
    options.strand_opacity = afm::strand_part_opacity;
    render::MeshRenderer renderer(options);
    renderer.set_mesh(model.neutral);
    render::set_model_eye_texture(renderer, model);
    const render::Camera camera = render::player_camera(model, size, size);
    renderer.set_camera(camera);
    const auto pixel = [&](const Eigen::Vector3f& p) -> Eigen::Vector2f
    { return camera.project(p, size, size).head<2>(); };

    // The pupil's centre turns on the sphere of the iris plane: the front pole's distance from the centre
    // times cos(limbus angle).
    const render::ProceduralEyeOptions eye_options;
    const char* outline_fdps[2][6] = {{"3.7", "3.11", "3.1", "3.13", "3.3", "3.9"},
                                      {"3.12", "3.8", "3.2", "3.14", "3.4", "3.10"}};
    afm::FapBlender blender(model);
    Eigen::Matrix3Xf positions;
    track::IrisLocator locator;
    Eigen::Vector2f straight[2];
    float worst = 0;
    const std::pair<double, double> gazes[] = {{0, 0}, {15, 0}, {-15, 0}, {0, 12}, {0, -12}, {10, -8}};
    for (const auto& [yaw_deg, pitch_deg] : gazes)
    {
        mpeg4::FapFrame frame;
        for (const int fap : {23, 24})
        {
            frame.set(mpeg4::FapId{fap}, yaw_deg * degree / 1e-5);
        }
        for (const int fap : {25, 26})
        {
            frame.set(mpeg4::FapId{fap}, pitch_deg * degree / 1e-5);
        }
        blender.apply(blender.pose(frame), positions);
        renderer.update_positions(positions);
        cv::Mat gray;
        cv::cvtColor(renderer.render(), gray, cv::COLOR_BGR2GRAY);
        cv::Mat gray_f32;
        gray.convertTo(gray_f32, CV_32F);
        const Eigen::Vector3f gaze =
            (Eigen::AngleAxisf(static_cast<float>(yaw_deg * degree), Eigen::Vector3f::UnitY()) *
             Eigen::AngleAxisf(static_cast<float>(pitch_deg * degree), Eigen::Vector3f::UnitX()))
                .toRotationMatrix()
                .col(2);
        for (int e = 0; e < 2; ++e)
        {
            const afm::EyeRig& eye = e == 0 ? model.left_eye : model.right_eye;
            float front = 0;
            for (const auto v : eye.vertices)
            {
                front = std::max(front, model.neutral.positions(2, v) - eye.centre.z());
            }
            const float plane = front * static_cast<float>(std::cos(eye_options.iris_angle_deg * degree));
            const Eigen::Vector2f truth = pixel(eye.centre + plane * gaze);
            track::EyeOutline outline;
            const auto at = [&](int k) { return pixel(model.fdp_positions.at(outline_fdps[e][k])); };
            outline.outer_corner = at(0);
            outline.inner_corner = at(1);
            outline.upper_lid = {at(2), at(3)};
            outline.lower_lid = {at(4), at(5)};
            const track::IrisObservation iris = locator.locate(gray_f32, outline);
            ASSERT_TRUE(iris.found);
            EXPECT_TRUE(iris.open) << "eye " << e << " gaze " << yaw_deg << "," << pitch_deg << ": openness "
                                   << iris.openness << ", contrast " << iris.contrast;
            worst = std::max(worst, (iris.centre_px - truth).norm());
            EXPECT_LT((iris.centre_px - truth).norm(), 1.5)
                << "eye " << e << " gaze " << yaw_deg << "," << pitch_deg << ": truth " << truth.transpose()
                << " found " << iris.centre_px.transpose() << " (eye width "
                << (outline.outer_corner - outline.inner_corner).norm() << " px)";
            if (yaw_deg == 0 && pitch_deg == 0)
            {
                straight[e] = iris.centre_px;
            }
            else
            {
                // MPEG-4 signs through blender and renderer: yaw > 0 (the face's left) is the image's right,
                // pitch > 0 (down) the image's down.
                const Eigen::Vector2f moved = iris.centre_px - straight[e];
                if (yaw_deg != 0)
                {
                    EXPECT_EQ(moved.x() > 0, yaw_deg > 0) << "eye " << e;
                }
                if (pitch_deg != 0)
                {
                    EXPECT_EQ(moved.y() > 0, pitch_deg > 0) << "eye " << e;
                }
            }
        }
    }
    RecordProperty("worst_error_px", std::to_string(worst));
    std::printf("worst iris error %.2f px\n", worst);
}

} // namespace
} // namespace facedrive
