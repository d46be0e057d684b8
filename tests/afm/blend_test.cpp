#include "afm/blend.hpp"
#include "afm/synthetic.hpp"
#include "support/allocation_counter.hpp"

#include <gtest/gtest.h>
#include <numbers>

namespace facedrive::afm
{
namespace
{

mpeg4::FapFrame frame_with(std::initializer_list<std::pair<int, double>> values)
{
    mpeg4::FapFrame frame;
    for (const auto& [fap, value] : values)
    {
        frame.set(mpeg4::FapId{fap}, value);
    }
    return frame;
}

TEST(AfmBlend, ZeroFrameIsNeutral)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    Eigen::Matrix3Xf positions;
    Eigen::Matrix3Xf normals;
    blender.apply(blender.pose(mpeg4::FapFrame{}), positions, &normals);
    EXPECT_EQ((positions - model.neutral.positions).cwiseAbs().maxCoeff(), 0.0f);
    EXPECT_LE((normals - model.neutral.normals).cwiseAbs().maxCoeff(), 1e-6f);
    EXPECT_TRUE(blender.missing_faps().empty());
}

TEST(AfmBlend, SingleFapAtReferenceValueReproducesTheTarget)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model, BlendOptions{.fill_lip_pairs = false}); // one FAP, one target
    Eigen::Matrix3Xf positions;
    for (const auto& target : model.targets)
    {
        blender.apply(blender.pose(frame_with({{target.fap, target.reference_value}})), positions);
        // Exactly: neutral + 1.0f * delta is what a one-target blend computes, float for float.
        const Eigen::Matrix3Xf expected = model.neutral.positions + target.position_deltas;
        EXPECT_EQ((positions - expected).cwiseAbs().maxCoeff(), 0.0f) << "FAP " << target.fap;
    }
}

TEST(AfmBlend, AValueUsesTheTargetOfItsSignElseExtrapolatesTheOther)
{
    const FaceModel model = make_synthetic_face_model(); // FAPs 5 and 59 have a target per direction
    const int raise = model.find_target(5, 1.0), lower = model.find_target(5, -1.0);
    ASSERT_GE(raise, 0);
    ASSERT_GE(lower, 0);
    ASSERT_NE(raise, lower);
    EXPECT_LT(model.targets[static_cast<std::size_t>(lower)].reference_value, 0.0);
    FapBlender blender(model, BlendOptions{.fill_lip_pairs = false});
    const FramePose up = blender.pose(frame_with({{5, 256.0}}));
    EXPECT_FLOAT_EQ(up.weights[static_cast<std::size_t>(raise)], 0.5f);
    EXPECT_EQ(up.weights[static_cast<std::size_t>(lower)], 0.0f);
    const FramePose down = blender.pose(frame_with({{5, -256.0}}));
    EXPECT_EQ(down.weights[static_cast<std::size_t>(raise)], 0.0f);
    EXPECT_FLOAT_EQ(down.weights[static_cast<std::size_t>(lower)], 0.5f);
    // FAP 3 has one direction only: a negative value runs its target backwards.
    const FramePose back = blender.pose(frame_with({{3, -256.0}}));
    EXPECT_FLOAT_EQ(back.weights[static_cast<std::size_t>(model.find_target(3, -1.0))], -0.5f);
    EXPECT_EQ(model.find_target(3, -1.0), model.find_target(3, 1.0));
    EXPECT_EQ(model.targets[static_cast<std::size_t>(lower)].name, "raise_b_midlip_neg");
}

TEST(AfmBlend, IsLinearAndMatchesTheAllTargetsLoop)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    const auto frame = frame_with({{3, 256.0}, {4, -100.0}, {53, 700.0}, {60, 30.0}});
    const FramePose pose = blender.pose(frame);
    EXPECT_FLOAT_EQ(pose.weights[static_cast<std::size_t>(model.find_target(3))], 0.5f);
    Eigen::Matrix3Xf fast;
    Eigen::Matrix3Xf reference;
    blender.apply(pose, fast);
    blend_all_targets(model, pose, reference);
    EXPECT_LE((fast - reference).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(AfmBlend, VisemeAndExpressionUseTheirDefinitions)
{
    const FaceModel model = make_synthetic_face_model(); // viseme 10 = {3: 400}, expression 1 = {60: 300}
    FapBlender blender(model);
    mpeg4::FapFrame frame;
    frame.mask.set(0);
    frame.viseme = {10, 0, 63, 0}; // all viseme 10
    frame.mask.set(1);
    frame.expression = {1, 21, 0, 0, 0, 0}; // joy at 1/3
    const FramePose pose = blender.pose(frame);
    EXPECT_FLOAT_EQ(pose.weights[static_cast<std::size_t>(model.find_target(3))], 400.0f / 512.0f);
    EXPECT_FLOAT_EQ(pose.weights[static_cast<std::size_t>(model.find_target(60))], 300.0f / 3.0f / 512.0f);

    frame.viseme = {10, 1, 21, 0}; // 1/3 of viseme 10, 2/3 of viseme 1 = {60: 200, 3: -100}
    frame.expression = {};
    const FramePose mix = blender.pose(frame);
    EXPECT_NEAR(mix.weights[static_cast<std::size_t>(model.find_target(3))], (400.0 / 3 - 200.0 / 3) / 512.0,
                1e-6);
    EXPECT_NEAR(mix.weights[static_cast<std::size_t>(model.find_target(60))], (400.0 / 3) / 512.0, 1e-6);
}

TEST(AfmBlend, LipPairFillCopiesTheGivenMember)
{
    const FaceModel model = make_synthetic_face_model(); // has 12 and 59
    FapBlender blender(model);
    const FramePose pose = blender.pose(frame_with({{12, 256.0}}));
    EXPECT_FLOAT_EQ(pose.weights[static_cast<std::size_t>(model.find_target(59))], 0.5f);
    const FramePose both = blender.pose(frame_with({{12, 256.0}, {59, 0.0}}));
    EXPECT_FLOAT_EQ(both.weights[static_cast<std::size_t>(model.find_target(59))], 0.0f);
}

TEST(AfmBlend, MissingFapsAreReportedOnce)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    (void)blender.pose(frame_with({{3, 100.0}, {61, 50.0}, {44, 10.0}}));
    (void)blender.pose(frame_with({{61, 20.0}}));
    EXPECT_EQ(blender.missing_faps(), (std::vector<int>{44, 61}));
}

TEST(AfmBlend, HeadRotationIsRigidAboutThePivotWithTableSigns)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    Eigen::Matrix3Xf positions;
    // head_yaw +pi/2 (1e-5 rad units): the gaze (+Z) turns to the face's left (+X).
    const double quarter = std::numbers::pi / 2 / 1e-5;
    blender.apply(blender.pose(frame_with({{49, quarter}})), positions);
    const Eigen::Vector3f pivot = model.head_pivot;
    const Eigen::Vector3f front = model.neutral.positions.col(0) - pivot; // any vertex
    const Eigen::Vector3f moved = positions.col(0) - pivot;
    EXPECT_NEAR(front.norm(), moved.norm(), 1e-5f);
    const Eigen::Vector3f expected =
        Eigen::AngleAxisf(static_cast<float>(std::numbers::pi / 2), Eigen::Vector3f::UnitY()) * front;
    EXPECT_LE((moved - expected).norm(), 1e-5f);
    // Pitch > 0 looks down: a point in front of the pivot goes down.
    blender.apply(blender.pose(frame_with({{48, 10000.0}})), positions);
    const Eigen::Index front_vertex = [&]
    {
        Eigen::Index best = 0;
        (model.neutral.positions.row(2)).maxCoeff(&best);
        return best;
    }();
    EXPECT_LT(positions(1, front_vertex), model.neutral.positions(1, front_vertex));
    EXPECT_TRUE(blender.missing_faps().empty());
}

TEST(AfmBlend, EyeRotationMovesOnlyTheEye)
{
    const FaceModel model = make_synthetic_face_model();
    ASSERT_FALSE(model.left_eye.vertices.empty());
    FapBlender blender(model);
    Eigen::Matrix3Xf positions;
    blender.apply(blender.pose(frame_with({{23, 20000.0}})), positions); // left eye yaw 0.2 rad
    for (Eigen::Index i = 0; i < positions.cols(); ++i)
    {
        const bool in_eye = std::binary_search(model.left_eye.vertices.begin(), model.left_eye.vertices.end(),
                                               static_cast<std::uint32_t>(i));
        const float moved = (positions.col(i) - model.neutral.positions.col(i)).norm();
        if (in_eye)
        {
            EXPECT_GT(moved, 0.0f);
            EXPECT_NEAR((positions.col(i) - model.left_eye.centre).norm(),
                        (model.neutral.positions.col(i) - model.left_eye.centre).norm(), 1e-5f);
        }
        else
        {
            EXPECT_EQ(moved, 0.0f) << "vertex " << i;
        }
    }
}

// A frame that exercises every part of the blend: morph targets of both signs, a viseme and an expression,
// eye and head rotations.
mpeg4::FapFrame busy_frame(double t)
{
    mpeg4::FapFrame frame = frame_with({{3, 300.0 * t},
                                        {4, -120.0},
                                        {5, -200.0 * t},
                                        {12, 80.0},
                                        {19, 150.0},
                                        {23, 9000.0 * t},
                                        {26, -4000.0},
                                        {48, 5000.0 * t},
                                        {49, -12000.0},
                                        {50, 3000.0}});
    return frame;
}

TEST(AfmBlend, LocalGeometryUnderTheHeadTransformIsTheFullBlend)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    Eigen::Matrix3Xf full, full_normals, local, local_normals;
    const FramePose pose = blender.pose(busy_frame(0.7));
    blender.apply(pose, full, &full_normals);
    blender.apply_local(pose, local, &local_normals);
    const Eigen::Affine3f head = blender.head_transform(pose);
    EXPECT_GT((local - full).cwiseAbs().maxCoeff(), 0.01f); // the head does turn
    EXPECT_LE(((head * local) - full).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_LE(((head.linear() * local_normals) - full_normals).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(AfmBlend, NormalsAreUnitLengthEverywhere)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    Eigen::Matrix3Xf positions, normals;
    blender.apply(blender.pose(busy_frame(1.0)), positions, &normals);
    EXPECT_GT((normals - model.neutral.normals).cwiseAbs().maxCoeff(), 0.01f); // the targets move normals
    EXPECT_LE((normals.colwise().norm().array() - 1.0f).abs().maxCoeff(), 1e-5f);
}

// The per-frame blend (pose + apply into reused buffers) allocates nothing after the first frame.
TEST(AfmBlend, PerFrameBlendDoesNotAllocateAfterTheFirstFrame)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    FramePose pose;
    Eigen::Matrix3Xf positions, normals, local, local_normals;
    std::vector<mpeg4::FapFrame> frames;
    for (int k = 0; k < 8; ++k)
    {
        frames.push_back(busy_frame(k / 8.0));
    }
    blender.pose(frames[0], pose); // the first frame sizes the buffers
    blender.apply(pose, positions, &normals);
    blender.apply_local(pose, local, &local_normals);
    testing::AllocationCounter counter;
    float checksum = 0;
    for (std::size_t k = 1; k < frames.size(); ++k)
    {
        blender.pose(frames[k], pose);
        blender.apply(pose, positions, &normals);
        blender.apply_local(pose, local, &local_normals);
        checksum += positions(0, 0) + local(1, 0) + blender.head_transform(pose)(0, 3);
    }
    EXPECT_EQ(counter.count(), 0u) << counter.bytes() << " bytes";
    EXPECT_TRUE(std::isfinite(checksum));
}

} // namespace
} // namespace facedrive::afm
