// The live FAP stream's messages (docs/fap-stream.md): one binary WebSocket message per tracked frame
// (FAP mask, values, frame number, capture time) and the JSON "hello" text message a client gets when it
// connects. Encoding and parsing are pure functions of their bytes, so the parser can be fuzzed and the
// web player's parser (web/js/stream_message.js) tested against the same layout.
#pragma once

#include "mpeg4/fap_frame.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace facedrive::serve
{

inline constexpr std::uint8_t fap_message_version = 1;
inline constexpr std::size_t fap_message_header_bytes = 30; // magic .. mask, before the values
// The largest message: header, FAP 1 and 2 fields, 66 float values.
inline constexpr std::size_t fap_message_max_bytes = fap_message_header_bytes + 4 + 6 + 66 * 4;

// How the sender got the frame's values.
enum class FrameSource : std::uint8_t
{
    Tracked = 0,    // fitted in this frame
    Redetected = 1, // fitted after a new face detection
    Lost = 2,       // tracking lost: the values are the last good frame's
    File = 3        // read from a .fap file
};

struct StreamFrame
{
    std::uint32_t sequence = 0; // per server session, +1 per published frame (a gap: frames dropped)
    double capture_time_ms = 0; // when the frame was captured, ms since the Unix epoch (system clock)
    FrameSource source = FrameSource::Tracked;
    mpeg4::FapFrame faps; // mask and the masked FAPs' values (others are not sent)
};

// Appends nothing: `out` is resized to the message (no allocation when its capacity is
// fap_message_max_bytes). FAP 1/2 fields are clamped to 0..255; values are sent as float32.
void encode_fap_message(const StreamFrame& frame, std::vector<std::uint8_t>& out);

// Parses one binary message; masked-out FAPs read as 0 (the receiver holds earlier values, see the
// docs). Throws Error saying what is wrong and at which byte (bad magic or version, wrong length,
// non-finite value).
[[nodiscard]] StreamFrame parse_fap_message(std::span<const std::uint8_t> bytes);

// What a client is told when it connects.
struct StreamHello
{
    std::string session;             // random hex id of this server run: a new one means the server restarted
    double frame_rate = 25;          // frames per second the stream is meant to be shown at
    std::string source;              // "live" (a camera or video tracked now) or "file" (a .fap played out)
    std::string head;                // URL of the .afm.glb to show the stream on (may be empty)
    std::uint32_t next_sequence = 0; // the sequence number of the next frame
};
[[nodiscard]] std::string hello_message_json(const StreamHello& hello);
[[nodiscard]] std::string end_message_json(); // {"type":"end"}: the source has no more frames

} // namespace facedrive::serve
