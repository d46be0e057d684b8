// ARKit-named morph targets made from a head's FAP targets: each equals what the FAP player shows for the
// shape's FAP values; they survive the .afm.glb round trip, leave FAP playback alone and pass the Khronos
// glTF-Validator.
#include "afm/blend.hpp"
#include "afm/gltf_animation.hpp"
#include "afm/gltf_io.hpp"
#include "afm/gltf_validator.hpp"
#include "afm/synthetic.hpp"
#include "interop/arkit_targets.hpp"

#include <filesystem>
#include <gtest/gtest.h>

namespace facedrive::interop
{
namespace
{
namespace fs = std::filesystem;

TEST(ArkitTargets, EachIsThePlayersPoseOfTheShapesFaps)
{
    afm::FaceModel model = afm::make_synthetic_face_model();
    const ArkitRetarget retarget = ArkitRetarget::load_default();
    const ArkitTargetsReport report = add_arkit_targets(model, retarget);
    ASSERT_EQ(model.named_targets.size(), 52u);
    EXPECT_EQ(model.named_targets[17].name, "jawOpen");
    // The synthetic head has FAP 3: jawOpen = 1024 / 512 times its open_jaw target.
    const int jaw = model.find_target(3);
    ASSERT_GE(jaw, 0);
    EXPECT_TRUE(model.named_targets[17].position_deltas.isApprox(
        model.targets[static_cast<std::size_t>(jaw)].position_deltas * 2.0f, 1e-4f));
    // It has no cheek, nose, tongue or jaw-shift targets: those shapes are empty and reported.
    const auto& empty = report.empty_shapes;
    EXPECT_NE(std::find(empty.begin(), empty.end(), "cheekPuff"), empty.end());
    EXPECT_NE(std::find(empty.begin(), empty.end(), "tongueOut"), empty.end());
    EXPECT_EQ(std::find(empty.begin(), empty.end(), "jawOpen"), empty.end());
    EXPECT_NE(std::find(report.missing_faps.begin(), report.missing_faps.end(), 39),
              report.missing_faps.end());
}

TEST(ArkitTargets, SurviveTheFileAndPassTheValidator)
{
    const fs::path dir = fs::temp_directory_path() / "facedrive_interop_targets";
    fs::create_directories(dir);
    afm::FaceModel model = afm::make_synthetic_face_model();
    (void)add_arkit_targets(model, ArkitRetarget::load_default());
    const fs::path file = dir / "arkit.afm.glb";
    afm::write_face_model_glb(file, model);
    const afm::FaceModel back = afm::read_face_model_glb(file);
    ASSERT_EQ(back.named_targets.size(), 52u);
    ASSERT_EQ(back.targets.size(), model.targets.size());
    for (std::size_t k = 0; k < 52; ++k)
    {
        EXPECT_EQ(back.named_targets[k].name, model.named_targets[k].name);
        EXPECT_TRUE(
            back.named_targets[k].position_deltas.isApprox(model.named_targets[k].position_deltas, 1e-6f) ||
            back.named_targets[k].position_deltas.isZero())
            << model.named_targets[k].name;
    }
    // FAP playback ignores them.
    mpeg4::FapFrame frame;
    frame.set({3}, 300);
    const afm::FaceModel plain = afm::make_synthetic_face_model();
    afm::FapBlender with(back), without(plain);
    Eigen::Matrix3Xf a, b;
    with.apply(with.pose(frame), a);
    without.apply(without.pose(frame), b);
    EXPECT_TRUE(a.isApprox(b));
    // The animated export keeps them (at weight 0) and reads back.
    afm::FaceAnimation animation;
    animation.frame_rate = 25;
    animation.poses = {with.pose(frame), with.pose(mpeg4::FapFrame{})};
    afm::write_animated_glb(dir / "animated.glb", back, animation);
    const auto animated = afm::read_animated_glb(dir / "animated.glb");
    EXPECT_EQ(animated.model.named_targets.size(), 52u);
    ASSERT_EQ(animated.animation.poses.size(), 2u);
    EXPECT_EQ(animated.animation.poses[0].weights.size(), back.targets.size());
    if (afm::test::gltf_validator_available())
    {
        for (const fs::path& f : {file, dir / "animated.glb"})
        {
            std::string output;
            EXPECT_EQ(afm::test::run_gltf_validator(f, output), 0) << output;
        }
    }
    fs::remove_all(dir);
}

} // namespace
} // namespace facedrive::interop
