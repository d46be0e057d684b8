// The VMC sender against a real OSC receiver (oscdump from liblo-tools): every frame's messages arrive
// with the right addresses, argument types and order, ending with /VMC/Ext/Blend/Apply; and a sender
// whose receiver is gone goes on without error.
#include "core/error.hpp"
#include "interop/vmc_sender.hpp"
#include "vmc_dump.hpp"

#include <gtest/gtest.h>

namespace facedrive::interop
{
namespace
{

TEST(VmcSender, RejectsABadDestination)
{
    const ArkitRetarget retarget = ArkitRetarget::load_default();
    EXPECT_THROW(VmcSender("127.0.0.1", retarget), Error);
    EXPECT_THROW(VmcSender("127.0.0.1:0", retarget), Error);
    EXPECT_THROW(VmcSender(":39539", retarget), Error);
    EXPECT_THROW(VmcSender("127.0.0.1:port", retarget), Error);
}

TEST(VmcSender, FramesArriveInOrderAtOscdump)
{
    test_util::OscDump dump;
    ASSERT_TRUE(dump.start()) << "oscdump (liblo-tools) did not start";
    const ArkitRetarget retarget = ArkitRetarget::load_default();
    VmcSender sender("127.0.0.1:" + std::to_string(dump.port()), retarget, VmcOptions{true});
    EXPECT_EQ(sender.messages_per_frame(), 4u + 12u + 52u + 1u);
    const int frames = 5;
    for (int i = 0; i < frames; ++i)
    {
        ArkitFrame f;
        f.weights[17] = 0.2f * static_cast<float>(i); // jawOpen
        EXPECT_TRUE(
            sender.send(f, Eigen::Quaternionf(Eigen::AngleAxisf(0.1f, Eigen::Vector3f::UnitY())), i / 30.0));
    }
    const auto lines = dump.wait_for("/VMC/Ext/Blend/Apply", frames);
    const auto parsed = test_util::parse_vmc_frames(lines);
    ASSERT_EQ(parsed.size(), static_cast<std::size_t>(frames)) << test_util::joined(lines);
    for (int i = 0; i < frames; ++i)
    {
        const test_util::VmcFrame& f = parsed[static_cast<std::size_t>(i)];
        EXPECT_EQ(f.error, "") << "frame " << i;
        EXPECT_EQ(f.blend_names.size(), 64u);
        EXPECT_EQ(f.blend_names[0], "A");
        EXPECT_EQ(f.blend_names[12], "EyeBlinkLeft");
        EXPECT_NEAR(f.time_s, i / 30.0, 1e-5);
        EXPECT_NEAR(f.blend_values[12 + 17], 0.2 * i, 1e-5); // JawOpen
        EXPECT_NEAR(f.blend_values[0], 0.2 * i, 1e-5);       // A = jawOpen
        // A turn to the face's left (+Y in the MPEG-4 frame) is -Y in VMC's left-handed frame.
        EXPECT_NEAR(f.head_quaternion[1], -std::sin(0.05), 1e-5);
    }
}

TEST(VmcSender, GoesOnWhenNobodyListens)
{
    int port = 0;
    {
        test_util::OscDump dump; // a port that was free a moment ago, now closed again
        ASSERT_TRUE(dump.start());
        port = dump.port();
    }
    const ArkitRetarget retarget = ArkitRetarget::load_default();
    VmcSender sender("127.0.0.1:" + std::to_string(port), retarget);
    for (int i = 0; i < 2000; ++i)
    {
        (void)sender.send(ArkitFrame{}, Eigen::Quaternionf::Identity(), i / 30.0);
    }
    EXPECT_EQ(sender.frames_sent() + sender.frames_dropped(), 2000u);
}

} // namespace
} // namespace facedrive::interop
