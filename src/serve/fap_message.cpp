#include "serve/fap_message.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

namespace facedrive::serve
{
namespace
{
static_assert(std::endian::native == std::endian::little, "the stream is little-endian; add byte swaps");

constexpr std::uint8_t magic[3] = {'F', 'A', 'P'};
constexpr std::size_t mask_offset = 21;
constexpr std::size_t mask_bytes = 9; // 68 bits
constexpr std::size_t viseme_fields = 4, expression_fields = 6;

template <typename T>
void put(std::uint8_t* at, T value)
{
    std::memcpy(at, &value, sizeof value);
}

template <typename T>
T get(const std::uint8_t* at)
{
    T value;
    std::memcpy(&value, at, sizeof value);
    return value;
}

std::uint8_t field_byte(int value)
{
    return static_cast<std::uint8_t>(std::clamp(value, 0, 255));
}

std::size_t message_size(const mpeg4::FapFrame& faps)
{
    std::size_t size = fap_message_header_bytes;
    size += faps.mask.test(0) ? viseme_fields : 0;
    size += faps.mask.test(1) ? expression_fields : 0;
    for (std::size_t i = 2; i < static_cast<std::size_t>(mpeg4::fap_count); ++i)
    {
        size += faps.mask.test(i) ? 4 : 0;
    }
    return size;
}

[[noreturn]] void fail(const std::string& what)
{
    throw Error("FAP stream message: " + what);
}

} // namespace

void encode_fap_message(const StreamFrame& frame, std::vector<std::uint8_t>& out)
{
    const auto& faps = frame.faps;
    out.resize(message_size(faps));
    std::uint8_t* p = out.data();
    std::memcpy(p, magic, 3);
    p[3] = fap_message_version;
    put<std::uint32_t>(p + 4, frame.sequence);
    put<std::uint32_t>(p + 8, static_cast<std::uint32_t>(std::max(faps.frame_number, 0)));
    put<double>(p + 12, frame.capture_time_ms);
    p[20] = static_cast<std::uint8_t>(frame.source);
    std::memset(p + mask_offset, 0, mask_bytes);
    for (std::size_t i = 0; i < static_cast<std::size_t>(mpeg4::fap_count); ++i)
    {
        if (faps.mask.test(i))
        {
            p[mask_offset + i / 8] |= static_cast<std::uint8_t>(1u << (i % 8));
        }
    }
    p += fap_message_header_bytes;
    if (faps.mask.test(0))
    {
        const auto& v = faps.viseme;
        for (const int field : {v.select1, v.select2, v.blend, v.def})
        {
            *p++ = field_byte(field);
        }
    }
    if (faps.mask.test(1))
    {
        const auto& e = faps.expression;
        for (const int field : {e.select1, e.intensity1, e.select2, e.intensity2, e.init_face, e.def})
        {
            *p++ = field_byte(field);
        }
    }
    for (std::size_t i = 2; i < static_cast<std::size_t>(mpeg4::fap_count); ++i)
    {
        if (faps.mask.test(i))
        {
            put<float>(p, static_cast<float>(faps.values[i]));
            p += 4;
        }
    }
}

StreamFrame parse_fap_message(std::span<const std::uint8_t> bytes)
{
    if (bytes.size() < fap_message_header_bytes)
    {
        fail("expected at least " + std::to_string(fap_message_header_bytes) + " bytes, got " +
             std::to_string(bytes.size()));
    }
    const std::uint8_t* p = bytes.data();
    if (std::memcmp(p, magic, 3) != 0)
    {
        fail("expected the magic 'FAP' at byte 0 (not a facedrive FAP frame)");
    }
    if (p[3] != fap_message_version)
    {
        fail("version " + std::to_string(p[3]) + " at byte 3; this reader knows version " +
             std::to_string(fap_message_version));
    }
    StreamFrame frame;
    frame.sequence = get<std::uint32_t>(p + 4);
    const auto frame_number = get<std::uint32_t>(p + 8);
    if (frame_number > static_cast<std::uint32_t>(INT32_MAX))
    {
        fail("frame number " + std::to_string(frame_number) + " at byte 8 is out of range");
    }
    frame.faps.frame_number = static_cast<int>(frame_number);
    frame.capture_time_ms = get<double>(p + 12);
    if (!std::isfinite(frame.capture_time_ms))
    {
        fail("the capture time at byte 12 is not a finite number");
    }
    if (p[20] > static_cast<std::uint8_t>(FrameSource::File))
    {
        fail("unknown frame source " + std::to_string(p[20]) + " at byte 20");
    }
    frame.source = static_cast<FrameSource>(p[20]);
    for (std::size_t i = 0; i < static_cast<std::size_t>(mpeg4::fap_count); ++i)
    {
        frame.faps.mask.set(i, (p[mask_offset + i / 8] >> (i % 8)) & 1u);
    }
    if ((p[mask_offset + mask_bytes - 1] & 0xF0u) != 0)
    {
        fail("mask bits beyond FAP 68 are set (byte 29)");
    }
    const std::size_t expected = message_size(frame.faps);
    if (bytes.size() != expected)
    {
        fail("the mask sets " + std::to_string(frame.faps.mask.count()) + " FAPs, so the message has " +
             std::to_string(expected) + " bytes, got " + std::to_string(bytes.size()));
    }
    p += fap_message_header_bytes;
    if (frame.faps.mask.test(0))
    {
        auto& v = frame.faps.viseme;
        v = {p[0], p[1], p[2], p[3]};
        p += viseme_fields;
    }
    if (frame.faps.mask.test(1))
    {
        auto& e = frame.faps.expression;
        e = {p[0], p[1], p[2], p[3], p[4], p[5]};
        p += expression_fields;
    }
    for (std::size_t i = 2; i < static_cast<std::size_t>(mpeg4::fap_count); ++i)
    {
        if (frame.faps.mask.test(i))
        {
            const float value = get<float>(p);
            if (!std::isfinite(value))
            {
                fail("the value of FAP " + std::to_string(i + 1) + " at byte " +
                     std::to_string(p - bytes.data()) + " is not a finite number");
            }
            frame.faps.values[i] = value;
            p += 4;
        }
    }
    return frame;
}

std::string hello_message_json(const StreamHello& hello)
{
    return nlohmann::json{{"type", "hello"},
                          {"protocol", fap_message_version},
                          {"session", hello.session},
                          {"frame_rate", hello.frame_rate},
                          {"source", hello.source},
                          {"head", hello.head},
                          {"next_sequence", hello.next_sequence}}
        .dump();
}

std::string end_message_json()
{
    return R"({"type":"end"})";
}

} // namespace facedrive::serve
