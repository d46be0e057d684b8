// A VMC protocol sender (OSC over UDP, https://protocol.vmc.info; liblo): per frame one OSC bundle with,
// in this order, /VMC/Ext/OK (1: the avatar is loaded), /VMC/Ext/T (seconds since the first frame),
// /VMC/Ext/Root/Pos ("root", position xyz, quaternion xyzw: identity), /VMC/Ext/Bone/Pos ("Head", local
// position 0 0 0, the head rotation from FAPs 48-50), then /VMC/Ext/Blend/Val (name, value) for the VRM 0
// presets (data/interop/arkit_faps.json `vrm0_presets`) and, for "perfect sync" avatars, the 52 ARKit
// shapes (Live Link spelling, "EyeBlinkLeft"), and last /VMC/Ext/Blend/Apply. VMC uses Unity's left-handed
// frame (+X the avatar's right): a rotation in the MPEG-4 face frame (+X the face's left) becomes
// (qx, -qy, -qz, qw).
//
// It never stalls the caller: the host is resolved once at construction, the socket is non-blocking, and a
// failed send (no receiver, full buffer) is counted and dropped. The bundle is built once; a frame only
// rewrites its float arguments (liblo serialises it into one buffer per send).
#pragma once

#include "interop/arkit.hpp"
#include "interop/arkit_retarget.hpp"
#include "interop/take_calibration.hpp"
#include "mpeg4/fap_frame.hpp"

#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace facedrive::interop
{

struct VmcOptions
{
    bool arkit_names = false; // also send the 52 ARKit shapes ("perfect sync")
};

class VmcSender
{
public:
    // `host_port` is "HOST:PORT" (receivers usually listen on 39539). Throws Error when it is malformed or
    // the host cannot be resolved.
    VmcSender(const std::string& host_port, const ArkitRetarget& retarget, VmcOptions options = {});
    ~VmcSender();
    VmcSender(const VmcSender&) = delete;
    VmcSender& operator=(const VmcSender&) = delete;

    // Sends one frame; `head` is the head rotation in the MPEG-4 face frame. Returns false when the
    // datagram could not be sent (it is dropped, nothing is retried).
    bool send(const ArkitFrame& frame, const Eigen::Quaternionf& head, double time_s);

    [[nodiscard]] std::size_t frames_sent() const noexcept { return sent_; }
    [[nodiscard]] std::size_t frames_dropped() const noexcept { return dropped_; }
    [[nodiscard]] std::size_t messages_per_frame() const noexcept;
    [[nodiscard]] const std::string& destination() const noexcept { return destination_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string destination_;
    std::size_t sent_ = 0, dropped_ = 0;
};

} // namespace facedrive::interop

namespace facedrive::interop
{

// FAP frames to VMC: an optional FAP calibration (take_calibration.hpp, e.g. saved by
// `track --save-arkit-calibration`), the FAP -> ARKit solve, the head rotation of FAPs 48-50, and the send.
// Allocation-free per frame; for one stream (not thread-safe).
class FapVmcStream
{
public:
    FapVmcStream(const std::string& host_port, ArkitRetarget retarget, VmcOptions options = {},
                 std::optional<TakeCalibration> calibration = std::nullopt);
    bool send(const mpeg4::FapFrame& faps, double time_s);
    [[nodiscard]] const VmcSender& sender() const noexcept { return sender_; }

private:
    ArkitRetarget retarget_;
    std::optional<TakeCalibration> calibration_;
    ArkitSolver solver_;
    VmcSender sender_;
    mpeg4::FapFrame calibrated_;
    ArkitFrame arkit_;
};

} // namespace facedrive::interop
