#include "interop/vmc_sender.hpp"

#include "afm/blend.hpp"
#include "core/error.hpp"

#include <charconv>
#include <cstring>
#include <fcntl.h>
#include <lo/lo.h>
#include <netdb.h>
#include <sys/socket.h>
#include <vector>

namespace facedrive::interop
{
namespace
{
void ignore_lo_error(int, const char*, const char*)
{
    // A sender has nothing to report from liblo's server side (it never receives).
}

// Where a float argument lives in a message's data. OSC aligns arguments to 4 bytes only, while lo_arg is
// a union with 8-byte members, so writing through the lo_arg* liblo hands out is a misaligned access
// (undefined behaviour, caught by UBSan); the bytes are written with memcpy instead.
using FloatSlot = unsigned char*;

FloatSlot float_slot(lo_arg* argument)
{
    return reinterpret_cast<FloatSlot>(argument);
}

void set_float(FloatSlot slot, float value)
{
    std::memcpy(slot, &value, sizeof value);
}

// "HOST:PORT" -> a numeric IPv4 address and the port, resolved once here so that no send ever waits for a
// name lookup.
std::pair<std::string, std::string> resolve(const std::string& host_port)
{
    const auto colon = host_port.rfind(':');
    int port = 0;
    const char* port_begin = host_port.data() + (colon == std::string::npos ? 0 : colon + 1);
    const char* port_end = host_port.data() + host_port.size();
    const auto [end, ec] = std::from_chars(port_begin, port_end, port);
    if (colon == std::string::npos || colon == 0 || ec != std::errc() || end != port_end || port < 1 ||
        port > 65535)
    {
        throw Error(
            "--vmc: expected HOST:PORT with a port 1-65535 (receivers usually listen on 39539), got '" +
            host_port + "'");
    }
    const std::string host = host_port.substr(0, colon);
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (::getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || found == nullptr)
    {
        throw Error("--vmc: cannot resolve the host '" + host + "' (an IPv4 address or name)");
    }
    char numeric[NI_MAXHOST] = {};
    const int rc =
        ::getnameinfo(found->ai_addr, found->ai_addrlen, numeric, sizeof numeric, nullptr, 0, NI_NUMERICHOST);
    ::freeaddrinfo(found);
    if (rc != 0)
    {
        throw Error("--vmc: cannot resolve the host '" + host + "'");
    }
    return {numeric, std::to_string(port)};
}
} // namespace

struct VmcSender::Impl
{
    const ArkitRetarget& retarget;
    VmcOptions options;
    lo_address address = nullptr;
    lo_server server = nullptr;
    lo_bundle bundle = nullptr;
    std::size_t messages = 0;
    // Float arguments rewritten per frame (pointers into the bundle's messages).
    FloatSlot time = nullptr;
    std::array<FloatSlot, 4> head_quaternion{};
    std::vector<FloatSlot> preset_values; // index-aligned with retarget.vrm_presets()
    std::vector<FloatSlot> shape_values;  // 52 when arkit_names
    std::vector<float> presets;           // scratch

    Impl(const ArkitRetarget& r, VmcOptions o) : retarget(r), options(o) {}

    ~Impl()
    {
        if (bundle != nullptr)
        {
            lo_bundle_free_recursive(bundle);
        }
        if (server != nullptr)
        {
            lo_server_free(server);
        }
        if (address != nullptr)
        {
            lo_address_free(address);
        }
    }

    // Adds a message and returns its arguments.
    lo_arg** add(const char* path, lo_message m)
    {
        lo_bundle_add_message(bundle, path, m);
        ++messages;
        return lo_message_get_argv(m);
    }

    void build()
    {
        bundle = lo_bundle_new(LO_TT_IMMEDIATE);
        lo_message ok = lo_message_new();
        lo_message_add_int32(ok, 1);
        add("/VMC/Ext/OK", ok);
        lo_message t = lo_message_new();
        lo_message_add_float(t, 0.0f);
        time = float_slot(add("/VMC/Ext/T", t)[0]);
        lo_message root = lo_message_new();
        lo_message_add_string(root, "root");
        for (const float v : {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f})
        {
            lo_message_add_float(root, v);
        }
        add("/VMC/Ext/Root/Pos", root);
        lo_message head = lo_message_new();
        lo_message_add_string(head, "Head");
        for (const float v : {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f})
        {
            lo_message_add_float(head, v);
        }
        lo_arg** head_args = add("/VMC/Ext/Bone/Pos", head);
        for (std::size_t i = 0; i < 4; ++i)
        {
            head_quaternion[i] = float_slot(head_args[4 + i]);
        }
        auto add_value = [&](const std::string& name)
        {
            lo_message m = lo_message_new();
            lo_message_add_string(m, name.c_str());
            lo_message_add_float(m, 0.0f);
            return float_slot(add("/VMC/Ext/Blend/Val", m)[1]);
        };
        for (const VrmPreset& p : retarget.vrm_presets())
        {
            preset_values.push_back(add_value(p.name));
        }
        if (options.arkit_names)
        {
            for (const auto name : arkit_shape_names())
            {
                shape_values.push_back(add_value(live_link_name(name)));
            }
        }
        add("/VMC/Ext/Blend/Apply", lo_message_new());
        presets.reserve(retarget.vrm_presets().size());
    }
};

VmcSender::VmcSender(const std::string& host_port, const ArkitRetarget& retarget, VmcOptions options)
    : impl_(std::make_unique<Impl>(retarget, options))
{
    const auto [host, port] = resolve(host_port);
    destination_ = host + ":" + port;
    impl_->address = lo_address_new(host.c_str(), port.c_str());
    impl_->server = lo_server_new_with_proto(nullptr, LO_UDP, ignore_lo_error);
    if (impl_->address == nullptr || impl_->server == nullptr)
    {
        throw Error("--vmc: cannot open a UDP socket to send to " + host_port);
    }
    const int fd = lo_server_get_socket_fd(impl_->server);
    if (fd < 0 || ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK) != 0)
    {
        throw Error("--vmc: cannot make the UDP socket non-blocking");
    }
    impl_->build();
}

VmcSender::~VmcSender() = default;

std::size_t VmcSender::messages_per_frame() const noexcept
{
    return impl_->messages;
}

bool VmcSender::send(const ArkitFrame& frame, const Eigen::Quaternionf& head, double time_s)
{
    Impl& m = *impl_;
    set_float(m.time, static_cast<float>(time_s));
    const Eigen::Quaternionf q = head.normalized();
    const std::array<float, 4> unity = {q.x(), -q.y(), -q.z(), q.w()}; // mirror X: right- to left-handed
    for (std::size_t i = 0; i < 4; ++i)
    {
        set_float(m.head_quaternion[i], unity[i]);
    }
    vrm_preset_values(m.retarget, frame, m.presets);
    for (std::size_t p = 0; p < m.preset_values.size(); ++p)
    {
        set_float(m.preset_values[p], m.presets[p]);
    }
    for (std::size_t k = 0; k < m.shape_values.size(); ++k)
    {
        set_float(m.shape_values[k], frame.weights[k]);
    }
    const bool ok = lo_send_bundle_from(m.address, m.server, m.bundle) >= 0;
    ++(ok ? sent_ : dropped_);
    return ok;
}

FapVmcStream::FapVmcStream(const std::string& host_port, ArkitRetarget retarget, VmcOptions options,
                           std::optional<TakeCalibration> calibration)
    : retarget_(std::move(retarget)), calibration_(std::move(calibration)), solver_(retarget_),
      sender_(host_port, retarget_, options)
{
    if (calibration_ && calibration_->kind != CalibrationKind::Fap)
    {
        throw Error(
            "--vmc: the calibration must be one of FAPs (track --save-arkit-calibration), not of ARKit "
            "weights");
    }
}

bool FapVmcStream::send(const mpeg4::FapFrame& faps, double time_s)
{
    const mpeg4::FapFrame* frame = &faps;
    if (calibration_)
    {
        calibrated_ = faps;
        apply_calibration(*calibration_, calibrated_);
        frame = &calibrated_;
    }
    solver_.solve(*frame, arkit_);
    auto au = [&](int fap) { return frame->has(mpeg4::FapId{fap}) ? frame->value(mpeg4::FapId{fap}) : 0.0; };
    return sender_.send(arkit_, afm::head_rotation(au(48), au(49), au(50)), time_s);
}

} // namespace facedrive::interop
