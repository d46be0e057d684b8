#include "afm/gltf_animation.hpp"
#include "afm/gltf_io.hpp"
#include "afm/gltf_validator.hpp"
#include "afm/synthetic.hpp"

#include <gtest/gtest.h>

namespace facedrive::afm
{
namespace
{

std::filesystem::path temp_file(const std::string& name)
{
    const auto dir = std::filesystem::temp_directory_path() / "facedrive_afm_tests";
    std::filesystem::create_directories(dir);
    return dir / name;
}

// A short performance: jaw and lip FAPs ramping, head and eyes turning.
FaceAnimation performance(const FaceModel& model, FapBlender& blender)
{
    FaceAnimation animation;
    animation.frame_rate = 25.0;
    for (int k = 0; k < 12; ++k)
    {
        mpeg4::FapFrame frame;
        frame.frame_number = k;
        frame.set(mpeg4::FapId{3}, 40.0 * k);
        frame.set(mpeg4::FapId{53}, -20.0 * k);
        frame.set(mpeg4::FapId{48}, 2000.0 * k);  // head pitch
        frame.set(mpeg4::FapId{49}, -1500.0 * k); // head yaw
        frame.set(mpeg4::FapId{23}, 3000.0 * k);  // left eye yaw
        frame.set(mpeg4::FapId{26}, -1000.0 * k); // right eye pitch
        animation.poses.push_back(blender.pose(frame));
    }
    (void)model;
    return animation;
}

TEST(AfmGltfAnimation, ReloadsWithTheSameFrameByFrameGeometry)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    const FaceAnimation animation = performance(model, blender);
    const auto path = temp_file("animated.glb");
    write_animated_glb(path, model, animation);

    const AnimatedFaceModel back = read_animated_glb(path);
    EXPECT_DOUBLE_EQ(back.animation.frame_rate, 25.0);
    ASSERT_EQ(back.animation.poses.size(), animation.poses.size());
    FapBlender reloaded(back.model);
    Eigen::Matrix3Xf expected;
    Eigen::Matrix3Xf actual;
    for (std::size_t k = 0; k < animation.poses.size(); ++k)
    {
        blender.apply(animation.poses[k], expected);
        reloaded.apply(back.animation.poses[k], actual);
        EXPECT_LE((expected - actual).cwiseAbs().maxCoeff(), 1e-5f) << "frame " << k;
    }
    // Still a plain AFM for read_face_model_glb.
    EXPECT_EQ(read_face_model_glb(path).targets.size(), model.targets.size());
}

TEST(AfmGltfAnimation, PassesKhronosValidator)
{
    if (!test::gltf_validator_available())
    {
        GTEST_SKIP() << "node or tools/node_modules/gltf-validator not installed";
    }
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    const auto path = temp_file("animated_validate.glb");
    write_animated_glb(path, model, performance(model, blender));
    std::string report;
    EXPECT_EQ(test::run_gltf_validator(path, report), 0) << report;
}

} // namespace
} // namespace facedrive::afm
