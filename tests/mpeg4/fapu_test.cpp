// Tests of FAPU measurement and the FAP-unit <-> displacement conversion.
#include "core/error.hpp"
#include "mpeg4/fap_frame.hpp"
#include "mpeg4/fapu.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace facedrive::mpeg4
{
namespace
{
// A hand-made neutral face in the MPEG-4 frame (+X the face's left), roughly the Xface magnitudes of
// MPEG4_FBA.md section 2: ES0 = 70, IRISD0 = 16, ENS0 = 52, MNS0 = 30, MW0 = 50.
// The message of the Error that measure_fapu throws for `face` (empty when it does not throw).
std::string fapu_error(const FdpPositions& face)
{
    try
    {
        (void)measure_fapu(face);
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

FdpPositions neutral_face()
{
    return {
        {"3.1", {35, 8, 10}},   {"3.3", {35, -8, 10}},   {"3.2", {-35, 8, 10}},  {"3.4", {-35, -8, 10}},
        {"3.5", {35, 0, 12}},   {"3.6", {-35, 0, 12}},   {"9.15", {0, -52, 30}}, {"2.2", {0, -82, 25}},
        {"8.3", {25, -84, 20}}, {"8.4", {-25, -84, 20}}, {"2.1", {0, -130, 15}},
    };
}

TEST(Fapu, MeasuresHandMadeNeutralFace)
{
    const FapuSet fapu = measure_fapu(neutral_face());
    EXPECT_DOUBLE_EQ(fapu.irisd0, 16);
    EXPECT_DOUBLE_EQ(fapu.es0, 70);
    EXPECT_DOUBLE_EQ(fapu.ens0, 52);
    EXPECT_DOUBLE_EQ(fapu.mns0, 30);
    EXPECT_DOUBLE_EQ(fapu.mw0, 50);
    EXPECT_DOUBLE_EQ(fapu.unit_size(FapuKind::MNS), 30.0 / 1024);
    EXPECT_DOUBLE_EQ(fapu.unit_size(FapuKind::AU), 1e-5);
}

TEST(Fapu, AveragesTheEyesAndAcceptsOneEye)
{
    auto face = neutral_face();
    face["3.2"].y() = 10; // right lids 18 apart
    EXPECT_DOUBLE_EQ(measure_fapu(face).irisd0, 17);
    face.erase("3.1");
    EXPECT_DOUBLE_EQ(measure_fapu(face).irisd0, 18);
}

TEST(Fapu, MissingPointsAreNamed)
{
    auto face = neutral_face();
    face.erase("9.15");
    face.erase("8.4");
    const std::string message = fapu_error(face);
    EXPECT_NE(message.find("missing feature point(s) 9.15, 8.4 ("), std::string::npos) << message;
}

TEST(Fapu, DegenerateDistanceIsNamed)
{
    auto face = neutral_face();
    std::swap(face["3.5"], face["3.6"]); // a mirrored face: ES0 negative
    const std::string message = fapu_error(face);
    EXPECT_NE(message.find("ES0"), std::string::npos) << message;
    EXPECT_NE(message.find("3.5.x - 3.6.x"), std::string::npos) << message;
    face = neutral_face();
    face["8.3"].x() = face["8.4"].x(); // zero mouth width
    EXPECT_NE(fapu_error(face).find("MW0"), std::string::npos);
}

TEST(Fapu, DisplacementConversionRoundTrips)
{
    const FapuSet fapu = measure_fapu(neutral_face());
    const Eigen::Vector3d jaw = fap_displacement(FapId{3}, 512, fapu);
    EXPECT_NEAR(jaw.y(), -15.0, 1e-12); // half of MNS0, downward
    EXPECT_EQ(jaw.x(), 0.0);
    EXPECT_NEAR(fap_value_from_displacement(FapId{3}, jaw, fapu), 512, 1e-9);
    const Eigen::Vector3d corner = fap_displacement(FapId{53}, 256, fapu);
    EXPECT_NEAR(corner.x(), 12.5, 1e-12); // 0.25 MW0 toward the face's left
    // Rotations: angle in radians times the axis.
    const Eigen::Vector3d yaw = fap_displacement(FapId{49}, 8700, fapu);
    EXPECT_NEAR(yaw.y(), 0.087, 1e-12);
    EXPECT_NEAR(fap_value_from_displacement(FapId{49}, yaw, fapu), 8700, 1e-9);
    // Only the component along the direction counts.
    EXPECT_NEAR(fap_value_from_displacement(FapId{3}, Eigen::Vector3d(5, -15, 3), fapu), 512, 1e-9);
    EXPECT_EQ(fap_displacement(FapId{1}, 10, fapu), Eigen::Vector3d::Zero());
    EXPECT_EQ(fap_value_from_displacement(FapId{29}, Eigen::Vector3d(1, 1, 1), fapu), 0.0);
    EXPECT_THROW((void)fap_value_from_displacement(FapId{3}, jaw, FapuSet{}), Error);
}

TEST(Fapu, ScaledFaceGivesIdenticalFapValues)
{
    const auto face = neutral_face();
    FdpPositions scaled;
    for (const auto& [name, position] : face)
    {
        scaled[name] = position * 1000.0;
    }
    const FapuSet fapu = measure_fapu(face);
    const FapuSet fapu_scaled = measure_fapu(scaled);
    EXPECT_DOUBLE_EQ(fapu_scaled.mw0, fapu.mw0 * 1000);
    for (const FapInfo& info : fap_table())
    {
        if (info.direction.isZero())
        {
            continue;
        }
        const double value = 317;
        const Eigen::Vector3d d = fap_displacement(info.id, value, fapu);
        const double scale = info.is_rotation ? 1.0 : 1000.0; // angles do not scale with the face
        const double back = fap_value_from_displacement(info.id, d * scale, fapu_scaled);
        EXPECT_EQ(std::lround(back), 317) << info.name;
        EXPECT_NEAR(back, value, 1e-9) << info.name;
    }
}

TEST(FapFrame, SetMarksTheMaskAndHoldConventionFillsGaps)
{
    FapSequence sequence;
    sequence.frames.resize(3);
    sequence.frames[0].set(FapId{3}, 100);
    sequence.frames[0].set(FapId{1}, 5); // FAP 1: only the mask bit
    sequence.frames[0].viseme = {1, 10, 40, 0};
    sequence.frames[2].set(FapId{3}, 300);
    EXPECT_TRUE(sequence.frames[0].has(FapId{3}));
    EXPECT_EQ(sequence.frames[0].values[0], 0.0);
    EXPECT_THROW(sequence.frames[0].set(FapId{69}, 1), Error);

    auto held = sequence;
    fill_masked_values(held, true);
    EXPECT_EQ(held.frames[1].value(FapId{3}), 100);
    EXPECT_FALSE(held.frames[1].has(FapId{3}));
    EXPECT_EQ(held.frames[1].viseme, (VisemeValue{1, 10, 40, 0}));
    EXPECT_EQ(held.frames[2].value(FapId{3}), 300);

    sequence.frames[1].values[2] = 7;
    fill_masked_values(sequence, false);
    EXPECT_EQ(sequence.frames[1].value(FapId{3}), 0);
    EXPECT_EQ(sequence.frames[1].viseme, VisemeValue{});
}
} // namespace
} // namespace facedrive::mpeg4
