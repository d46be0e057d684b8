#include "interop/live_link_csv.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>

namespace facedrive::interop
{
namespace
{

// What a header column holds.
struct Column
{
    int shape = -1;                   // 0..51, or
    std::optional<PoseChannel> angle; // a head/eye angle
};

struct RawTimecode
{
    int hours = 0, minutes = 0, seconds = 0;
    double frames = 0; // FF.fff
};

std::vector<std::string_view> split_fields(std::string_view line)
{
    std::vector<std::string_view> fields;
    std::size_t start = 0;
    while (true)
    {
        const std::size_t comma = line.find(',', start);
        fields.push_back(
            line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
        if (comma == std::string_view::npos)
        {
            return fields;
        }
        start = comma + 1;
    }
}

std::string_view trim(std::string_view s)
{
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    {
        s.remove_prefix(1);
    }
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    {
        s.remove_suffix(1);
    }
    return s;
}

bool equals_ignoring_case(std::string_view a, std::string_view b)
{
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                              [](char x, char y) {
                                                  return std::tolower(static_cast<unsigned char>(x)) ==
                                                         std::tolower(static_cast<unsigned char>(y));
                                              });
}

std::optional<double> parse_number(std::string_view s)
{
    s = trim(s);
    if (!s.empty() && s.front() == '+')
    {
        s.remove_prefix(1);
    }
    double value = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value))
    {
        return std::nullopt;
    }
    return value;
}

std::optional<int> parse_int(std::string_view s)
{
    s = trim(s);
    int value = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    {
        return std::nullopt;
    }
    return value;
}

// "HH:MM:SS:FF.fff" (the fraction optional).
std::optional<RawTimecode> parse_timecode(std::string_view s)
{
    s = trim(s);
    std::array<std::string_view, 4> parts;
    for (std::size_t i = 0; i < 4; ++i)
    {
        const std::size_t colon = s.find(':');
        if ((i < 3) == (colon == std::string_view::npos))
        {
            return std::nullopt;
        }
        parts[i] = s.substr(0, colon);
        s = i < 3 ? s.substr(colon + 1) : std::string_view{};
    }
    const auto h = parse_int(parts[0]), m = parse_int(parts[1]), sec = parse_int(parts[2]);
    const auto f = parse_number(parts[3]);
    if (!h || !m || !sec || !f || *h < 0 || *m < 0 || *m > 59 || *sec < 0 || *sec > 59 || *f < 0 || *f >= 120)
    {
        return std::nullopt;
    }
    return RawTimecode{*h, *m, *sec, *f};
}

std::vector<Column> parse_header(std::string_view line, const std::string& source)
{
    const auto fields = split_fields(line);
    if (fields.size() < 2 || !equals_ignoring_case(trim(fields[0]), "Timecode") ||
        !equals_ignoring_case(trim(fields[1]), "BlendShapeCount"))
    {
        throw Error(
            at_file_line(source, 1, "expected the Live Link Face header 'Timecode,BlendShapeCount,...'"));
    }
    std::vector<Column> columns;
    std::array<bool, arkit_shape_count> seen_shape{};
    std::array<bool, pose_channel_count> seen_angle{};
    for (std::size_t i = 2; i < fields.size(); ++i)
    {
        const std::string_view name = trim(fields[i]);
        Column column;
        if (const auto shape = find_arkit_shape(name))
        {
            column.shape = *shape;
        }
        else if (const auto angle = find_pose_channel(name))
        {
            column.angle = angle;
        }
        else
        {
            throw Error(at_file_line(source, 1,
                                     "column " + std::to_string(i + 1) + " '" + std::string(name) +
                                         "' is neither an ARKit blendshape nor a Live Link head/eye angle"));
        }
        bool& seen = column.shape >= 0 ? seen_shape[static_cast<std::size_t>(column.shape)]
                                       : seen_angle[static_cast<std::size_t>(*column.angle)];
        if (seen)
        {
            throw Error(at_file_line(source, 1, "column '" + std::string(name) + "' appears twice"));
        }
        seen = true;
        columns.push_back(column);
    }
    for (int k = 0; k < arkit_shape_count; ++k)
    {
        if (!seen_shape[static_cast<std::size_t>(k)])
        {
            throw Error(at_file_line(source, 1,
                                     "missing column '" + live_link_name(arkit_shape_names()[k]) +
                                         "' (all 52 ARKit blendshapes are needed)"));
        }
    }
    return columns;
}

// The most common positive step between successive timecodes, in timecode frames.
double typical_step(const std::vector<double>& frames_since_midnight)
{
    std::vector<double> steps;
    for (std::size_t i = 1; i < frames_since_midnight.size(); ++i)
    {
        const double d = frames_since_midnight[i] - frames_since_midnight[i - 1];
        if (d > 1e-6)
        {
            steps.push_back(d);
        }
    }
    if (steps.empty())
    {
        return 0;
    }
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                     steps.end());
    return steps[steps.size() / 2];
}

void write_value(std::ostream& out, double value)
{
    char buffer[64];
    if (std::abs(value) < 5e-11) // never "-0.0000000000"
    {
        value = 0;
    }
    std::snprintf(buffer, sizeof buffer, "%.10f", value);
    out << ',' << buffer;
}

} // namespace

std::string live_link_header()
{
    std::string header = "Timecode,BlendShapeCount";
    for (const auto name : arkit_shape_names())
    {
        header += "," + live_link_name(name);
    }
    for (const auto name : pose_channel_names())
    {
        header += ",";
        header += name;
    }
    return header;
}

LiveLinkTake parse_live_link_csv(std::string_view text, const std::string& source_name)
{
    std::size_t line_number = 0;
    std::size_t position = 0;
    auto next_line = [&](std::string_view& line)
    {
        if (position >= text.size())
        {
            return false;
        }
        const std::size_t end = text.find('\n', position);
        line = text.substr(position, end == std::string_view::npos ? std::string_view::npos : end - position);
        position = end == std::string_view::npos ? text.size() : end + 1;
        ++line_number;
        if (!line.empty() && line.back() == '\r')
        {
            line.remove_suffix(1);
        }
        return true;
    };
    std::string_view line;
    if (!next_line(line) || trim(line).empty())
    {
        throw Error(at_file_line(source_name, 1, "empty file: expected the Live Link Face header"));
    }
    if (line.substr(0, 3) == "\xEF\xBB\xBF") // a UTF-8 byte order mark from spreadsheet programs
    {
        line.remove_prefix(3);
    }
    const std::vector<Column> columns = parse_header(line, source_name);
    const std::size_t field_count = columns.size() + 2;

    LiveLinkTake take;
    std::vector<RawTimecode> timecodes;
    bool head[3] = {false, false, false}, eyes[4] = {false, false, false, false};
    for (const Column& c : columns)
    {
        if (c.angle && static_cast<int>(*c.angle) < 3)
        {
            head[static_cast<int>(*c.angle)] = true;
        }
        const std::array<PoseChannel, 4> eye_axes = {PoseChannel::LeftEyeYaw, PoseChannel::LeftEyePitch,
                                                     PoseChannel::RightEyeYaw, PoseChannel::RightEyePitch};
        for (std::size_t k = 0; k < 4; ++k)
        {
            eyes[k] = eyes[k] || (c.angle && *c.angle == eye_axes[k]);
        }
    }
    const bool has_head = head[0] && head[1] && head[2];
    const bool has_eyes = eyes[0] && eyes[1] && eyes[2] && eyes[3];
    std::vector<std::string_view> fields;
    while (next_line(line))
    {
        if (trim(line).empty())
        {
            continue;
        }
        fields = split_fields(line);
        if (fields.size() < field_count)
        {
            throw Error(at_file_line(source_name, line_number,
                                     "truncated row: " + std::to_string(fields.size()) +
                                         " fields, the header has " + std::to_string(field_count)));
        }
        if (fields.size() > field_count)
        {
            throw Error(at_file_line(source_name, line_number,
                                     std::to_string(fields.size()) + " fields, the header has " +
                                         std::to_string(field_count)));
        }
        const auto timecode = parse_timecode(fields[0]);
        if (!timecode)
        {
            throw Error(
                at_file_line(source_name, line_number,
                             "timecode '" + std::string(trim(fields[0])) + "' is not HH:MM:SS:FF.fff"));
        }
        const auto count = parse_int(fields[1]);
        if (!count || *count != static_cast<int>(columns.size()))
        {
            throw Error(at_file_line(source_name, line_number,
                                     "BlendShapeCount '" + std::string(trim(fields[1])) +
                                         "', the header has " + std::to_string(columns.size()) +
                                         " value columns"));
        }
        ArkitFrame frame;
        frame.has_head_pose = has_head;
        frame.has_eye_pose = has_eyes;
        for (std::size_t i = 0; i < columns.size(); ++i)
        {
            const auto value = parse_number(fields[i + 2]);
            // Values are kept as float, where a finite double beyond its range would become infinite.
            const bool beyond_float = value && std::abs(*value) > std::numeric_limits<float>::max();
            if (!value || beyond_float)
            {
                const Column& c = columns[i];
                const std::string name = c.shape >= 0
                                             ? live_link_name(arkit_shape_names()[c.shape])
                                             : std::string(pose_channel_names()[static_cast<int>(*c.angle)]);
                throw Error(at_file_line(
                    source_name, line_number,
                    "column '" + name + "': '" + std::string(trim(fields[i + 2])) +
                        (beyond_float ? "' is beyond single precision" : "' is not a finite number")));
            }
            if (columns[i].shape >= 0)
            {
                frame.weights[static_cast<std::size_t>(columns[i].shape)] = static_cast<float>(*value);
            }
            else
            {
                frame.pose[static_cast<std::size_t>(*columns[i].angle)] = static_cast<float>(*value);
            }
        }
        take.frames.push_back(frame);
        timecodes.push_back(*timecode);
    }
    if (take.frames.empty())
    {
        throw Error(at_file_line(source_name, line_number, "no frames after the header"));
    }
    const bool sixty =
        std::any_of(timecodes.begin(), timecodes.end(), [](const RawTimecode& t) { return t.frames >= 30; });
    take.timecode_rate = sixty ? 60 : 30;
    std::vector<double> frames_since_midnight;
    for (const RawTimecode& t : timecodes)
    {
        frames_since_midnight.push_back(
            (t.hours * 3600.0 + t.minutes * 60.0 + t.seconds) * take.timecode_rate + t.frames);
        take.times_s.push_back(frames_since_midnight.back() / take.timecode_rate);
    }
    const double step = typical_step(frames_since_midnight);
    if (step > 0)
    {
        const double rate = take.timecode_rate / step;
        take.frame_rate = std::abs(rate - std::round(rate)) < 0.01 * rate ? std::round(rate) : rate;
    }
    return take;
}

LiveLinkTake read_live_link_csv(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        throw Error(path.string() + ": cannot open the Live Link Face CSV");
    }
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    return parse_live_link_csv(text, path.string());
}

std::string format_timecode(double seconds, double timecode_rate)
{
    if (!(seconds >= 0) || !(timecode_rate > 0))
    {
        throw Error("timecode: the time must be >= 0 and the rate > 0");
    }
    // In thousandths of a timecode frame, so that rounding carries into the seconds.
    const auto milli = static_cast<long long>(std::llround(seconds * timecode_rate * 1000.0));
    const auto per_second = static_cast<long long>(std::llround(timecode_rate * 1000.0));
    const long long total_seconds = milli / per_second;
    const long long rest = milli % per_second;
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "%02lld:%02lld:%02lld:%02lld.%03lld", total_seconds / 3600,
                  total_seconds / 60 % 60, total_seconds % 60, rest / 1000, rest % 1000);
    return buffer;
}

void write_live_link_stream(std::ostream& out, const LiveLinkTake& take)
{
    out << live_link_header() << '\n';
    const bool own_times = take.times_s.size() == take.frames.size();
    const double rate = take.frame_rate > 0 ? take.frame_rate : 30;
    for (std::size_t k = 0; k < take.frames.size(); ++k)
    {
        const ArkitFrame& f = take.frames[k];
        out << format_timecode(own_times ? take.times_s[k] : static_cast<double>(k) / rate,
                               take.timecode_rate)
            << ',' << arkit_shape_count + pose_channel_count;
        for (const float w : f.weights)
        {
            write_value(out, w);
        }
        for (int c = 0; c < pose_channel_count; ++c)
        {
            const bool head = c < 3;
            write_value(out, (head ? f.has_head_pose : f.has_eye_pose) ? f.pose[static_cast<std::size_t>(c)]
                                                                       : 0.0);
        }
        out << '\n';
    }
}

void write_live_link_csv(const std::filesystem::path& path, const LiveLinkTake& take)
{
    write_file_atomically(path, [&](std::ostream& out) { write_live_link_stream(out, take); });
}

} // namespace facedrive::interop
