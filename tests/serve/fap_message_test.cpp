// The stream message: encode -> parse is the identity on mask, values (as float32), FAP 1/2 fields,
// frame number, sequence, capture time and source; the size is the header plus what the mask sets; every
// kind of malformed message is refused with a message saying what is wrong.
#include "core/error.hpp"
#include "serve/fap_message.hpp"

#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>

namespace facedrive::serve
{
namespace
{

StreamFrame sample_frame()
{
    StreamFrame frame;
    frame.sequence = 123456;
    frame.capture_time_ms = 1765929600123.25;
    frame.source = FrameSource::Redetected;
    frame.faps.frame_number = 4242;
    frame.faps.set(mpeg4::FapId{1}, 0);
    frame.faps.viseme = {10, 1, 40, 0};
    frame.faps.set(mpeg4::FapId{2}, 0);
    frame.faps.expression = {1, 50, 3, 20, 0, 1};
    for (const auto& [fap, value] : {std::pair{3, 300.0}, {5, -12.5}, {48, 30000.0}, {59, -60.0}, {68, 7.0}})
    {
        frame.faps.set(mpeg4::FapId{fap}, value);
    }
    return frame;
}

TEST(FapMessage, RoundTripsEveryField)
{
    const StreamFrame frame = sample_frame();
    std::vector<std::uint8_t> bytes;
    encode_fap_message(frame, bytes);
    EXPECT_EQ(bytes.size(), fap_message_header_bytes + 4 + 6 + 5 * 4);
    const StreamFrame back = parse_fap_message(bytes);
    EXPECT_EQ(back.sequence, frame.sequence);
    EXPECT_EQ(back.capture_time_ms, frame.capture_time_ms);
    EXPECT_EQ(back.source, frame.source);
    EXPECT_EQ(back.faps, frame.faps); // values are integers or halves: exact in float32
}

TEST(FapMessage, ValuesTravelAsFloat32)
{
    StreamFrame frame;
    frame.faps.set(mpeg4::FapId{3}, 0.1);
    std::vector<std::uint8_t> bytes;
    encode_fap_message(frame, bytes);
    EXPECT_EQ(parse_fap_message(bytes).faps.values[2], static_cast<double>(0.1f));
}

TEST(FapMessage, EncodingReusesTheBuffer)
{
    std::vector<std::uint8_t> bytes;
    bytes.reserve(fap_message_max_bytes);
    const auto* data = bytes.data();
    StreamFrame frame = sample_frame();
    for (int f = 3; f <= 68; ++f)
    {
        frame.faps.set(mpeg4::FapId{f}, f);
    }
    encode_fap_message(frame, bytes);
    EXPECT_EQ(bytes.size(), fap_message_max_bytes);
    EXPECT_EQ(bytes.data(), data);
}

std::string parse_error(const std::vector<std::uint8_t>& bytes)
{
    try
    {
        (void)parse_fap_message(bytes);
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

TEST(FapMessage, MalformedMessagesAreRefusedSayingWhy)
{
    std::vector<std::uint8_t> good;
    encode_fap_message(sample_frame(), good);

    EXPECT_NE(parse_error({good.begin(), good.begin() + 10}).find("at least 30 bytes"), std::string::npos);
    auto bad = good;
    bad[0] = 'X';
    EXPECT_NE(parse_error(bad).find("magic"), std::string::npos);
    bad = good;
    bad[3] = 9;
    EXPECT_NE(parse_error(bad).find("version 9"), std::string::npos);
    bad = good;
    bad.push_back(0);
    EXPECT_NE(parse_error(bad).find("got " + std::to_string(good.size() + 1)), std::string::npos);
    bad = good;
    bad[29] |= 0x80;
    EXPECT_NE(parse_error(bad).find("beyond FAP 68"), std::string::npos);
    bad = good;
    bad[20] = 7;
    EXPECT_NE(parse_error(bad).find("frame source"), std::string::npos);
    bad = good;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bad.data() + bad.size() - 4, &nan, 4);
    EXPECT_NE(parse_error(bad).find("FAP 68"), std::string::npos);
    bad = good;
    const double inf = std::numeric_limits<double>::infinity();
    std::memcpy(bad.data() + 12, &inf, 8);
    EXPECT_NE(parse_error(bad).find("capture time"), std::string::npos);
}

TEST(FapMessage, HelloIsJson)
{
    StreamHello hello;
    hello.session = "abc";
    hello.frame_rate = 30;
    hello.source = "live";
    const std::string json = hello_message_json(hello);
    EXPECT_NE(json.find("\"type\":\"hello\""), std::string::npos);
    EXPECT_NE(json.find("\"session\":\"abc\""), std::string::npos);
    EXPECT_NE(json.find("\"protocol\":1"), std::string::npos);
}

} // namespace
} // namespace facedrive::serve
