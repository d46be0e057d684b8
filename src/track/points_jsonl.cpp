#include "track/points_jsonl.hpp"

#include "core/error.hpp"

#include <cmath>
#include <cstdio>

namespace facedrive::track
{
namespace
{
void append_number(std::string& out, double value, int decimals)
{
    if (!std::isfinite(value))
    {
        out += "null";
        return;
    }
    char buffer[32];
    const int n = std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
    out.append(buffer, static_cast<std::size_t>(n));
}

void append_point(std::string& out, float x, float y)
{
    out += '[';
    append_number(out, x, 2);
    out += ',';
    append_number(out, y, 2);
    out += ']';
}

void append_string(std::string& out, const std::string& text)
{
    out += '"';
    for (const char c : text)
    {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\')
        {
            out += '\\';
            out += c;
        }
        else if (u < 0x20)
        {
            char buffer[8];
            std::snprintf(buffer, sizeof buffer, "\\u%04x", u);
            out += buffer;
        }
        else
        {
            out += c;
        }
    }
    out += '"';
}

// "iris":{"left":{...} or null,"right":...}: null for an eye the locator did not find.
void append_irises(std::string& line, const IrisPair& irises)
{
    line += ",\"iris\":{";
    for (int e = 0; e < 2; ++e)
    {
        const IrisObservation& iris = irises[static_cast<std::size_t>(e)];
        line += e == 0 ? "\"left\":" : ",\"right\":";
        if (!iris.found)
        {
            line += "null";
            continue;
        }
        line += "{\"centre\":";
        append_point(line, iris.centre_px.x(), iris.centre_px.y());
        line += ",\"radius\":";
        if (iris.circle_fit)
        {
            append_number(line, iris.radius_px, 2);
        }
        else
        {
            line += "null";
        }
        line += ",\"openness\":";
        append_number(line, iris.openness, 3);
        line += ",\"contrast\":";
        append_number(line, iris.contrast, 3);
        line += ",\"range\":";
        append_number(line, iris.opening_range, 3);
        line += iris.open ? ",\"open\":true}" : ",\"open\":false}";
    }
    line += '}';
}
} // namespace

void append_points_line(std::string& line, const Frame& frame, const TrackedFrame& tracked,
                        const candide::FdpMap* fdp, const IrisPair* irises)
{
    line += "{\"frame\":";
    line += std::to_string(frame.index);
    line += ",\"source\":";
    if (frame.source)
    {
        append_string(line, *frame.source);
    }
    else
    {
        line += "null";
    }
    line += ",\"time\":";
    if (frame.time_s)
    {
        append_number(line, *frame.time_s, 4);
    }
    else
    {
        line += "null";
    }
    line += ",\"status\":\"";
    line += to_string(tracked.status);
    line += "\",\"quality\":";
    append_number(line, tracked.quality, 4);
    const bool has_shape = tracked.status != FrameStatus::Lost && tracked.shape.cols() > 0;
    line += ",\"vertices\":";
    if (!has_shape)
    {
        line += irises != nullptr ? "null,\"fdp\":null,\"iris\":null}\n" : "null,\"fdp\":null}\n";
        return;
    }
    line += '[';
    for (Eigen::Index i = 0; i < tracked.shape.cols(); ++i)
    {
        if (i > 0)
        {
            line += ',';
        }
        append_point(line, tracked.shape(0, i), tracked.shape(1, i));
    }
    line += "],\"fdp\":{";
    if (fdp != nullptr)
    {
        bool first = true;
        for (const auto& [name, point] : fdp->points())
        {
            bool in_range = true;
            for (int k = 0; k < point.count; ++k)
            {
                in_range = in_range && point.vertices[static_cast<std::size_t>(k)] < tracked.shape.cols();
            }
            if (!in_range)
            {
                continue;
            }
            line += first ? "\"" : ",\"";
            first = false;
            line += name;
            line += "\":";
            const Eigen::Vector2f p = point.on(tracked.shape);
            append_point(line, p.x(), p.y());
        }
    }
    line += '}';
    if (irises != nullptr)
    {
        append_irises(line, *irises);
    }
    line += "}\n";
}

PointsWriter::PointsWriter(const std::filesystem::path& target, const candide::FdpMap* fdp)
    : output_(target), stream_(output_.temp_path(), std::ios::binary | std::ios::trunc), fdp_(fdp)
{
    if (!stream_)
    {
        throw Error("cannot write " + output_.temp_path().string() + " (for " + target.string() + ")");
    }
}

void PointsWriter::write(const Frame& frame, const TrackedFrame& tracked, const IrisPair* irises)
{
    line_.clear();
    append_points_line(line_, frame, tracked, fdp_, irises);
    stream_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
}

void PointsWriter::commit()
{
    stream_.close();
    if (!stream_)
    {
        throw Error("error while writing " + output_.target_path().string());
    }
    output_.commit();
}

} // namespace facedrive::track
