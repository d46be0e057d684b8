// The Live Link Face CSV format (Epic's iPhone app; layout in ../shared/assets/ASSETS.md and
// docs/interop.md): a header `Timecode,BlendShapeCount,` + the 52 ARKit shapes in the app's capitalised
// spelling and order + `HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,
// RightEyePitch,RightEyeRoll`; then one row per frame: timecode `HH:MM:SS:FF.fff` (FF counts frames of
// the timecode rate, 60 in the app, .fff a sub-frame fraction), BlendShapeCount (the number of value
// columns, 61), and the values (weights 0..1, angles in radians, 10 decimals).
//
// Reading is tolerant of where a take came from, strict about what it says: columns may come in any order
// and in any of the three ARKit spellings, case-insensitively (arkit.hpp); all 52 shapes must be there, the
// angles are optional. A missing or unknown or repeated column, a BlendShapeCount that differs from the
// header, a field that is not a number, a truncated row or a malformed timecode throws Error
// "FILE:LINE: ...". Writing always produces the exact Live Link Face layout, header byte for byte.
#pragma once

#include "interop/arkit.hpp"

#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace facedrive::interop
{

struct LiveLinkTake
{
    std::vector<ArkitFrame> frames;
    std::vector<double> times_s; // per frame, from the timecode (seconds since 00:00:00:00)
    double frame_rate = 30;      // frames per second (read: estimated from the timecodes)
    double timecode_rate = 60;   // the FF unit: 60 in Live Link Face (read: 30 when FF never reaches 30)
};

// The header line Live Link Face writes (without the line break).
[[nodiscard]] std::string live_link_header();

// A pure parser over the whole text (for tests and fuzzing): `source_name` is the FILE of the errors.
[[nodiscard]] LiveLinkTake parse_live_link_csv(std::string_view text, const std::string& source_name);
[[nodiscard]] LiveLinkTake read_live_link_csv(const std::filesystem::path& path);

// Frame k's timecode is times_s[k] when the take has one time per frame, else k / frame_rate. Values are
// written with 10 decimals, angles as 0 when the frame has none. The file is written atomically.
void write_live_link_stream(std::ostream& out, const LiveLinkTake& take);
void write_live_link_csv(const std::filesystem::path& path, const LiveLinkTake& take);

// "HH:MM:SS:FF.fff" for a time in seconds at a timecode rate; throws Error for a negative time.
[[nodiscard]] std::string format_timecode(double seconds, double timecode_rate);

} // namespace facedrive::interop
