#include "render/tracked_video.hpp"

#include "core/error.hpp"
#include "core/json_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace facedrive::render
{

struct TrackedVideoPanel::Impl
{
    cv::VideoCapture capture;
    double fps = 25.0;
    std::vector<std::array<int, 3>> triangles;
    struct Track
    {
        std::string status;
        std::vector<cv::Point2f> vertices; // empty when lost
    };
    std::map<long, Track> tracks; // by video frame index
    long current = -1;            // index of `frame`
    cv::Mat frame;
    bool ended = false;
};

namespace
{

void draw(cv::Mat& image, const std::vector<std::array<int, 3>>& triangles, const std::string& status,
          const std::vector<cv::Point2f>& v)
{
    const double scale = std::max(1.0, image.rows / 360.0);
    if (!v.empty())
    {
        const cv::Scalar colour = status == "redetected" ? cv::Scalar(0, 220, 255) : cv::Scalar(80, 255, 80);
        for (const auto& t : triangles)
        {
            for (int e = 0; e < 3; ++e)
            {
                const auto a = static_cast<std::size_t>(t[static_cast<std::size_t>(e)]);
                const auto b = static_cast<std::size_t>(t[static_cast<std::size_t>((e + 1) % 3)]);
                if (a < v.size() && b < v.size())
                {
                    cv::line(image, v[a], v[b], colour, 1, cv::LINE_AA);
                }
            }
        }
    }
    const std::string label = status.empty() ? "no track" : status;
    cv::putText(image, label, cv::Point(static_cast<int>(6 * scale), static_cast<int>(16 * scale)),
                cv::FONT_HERSHEY_SIMPLEX, 0.45 * scale,
                v.empty() ? cv::Scalar(60, 60, 255) : cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

} // namespace

TrackedVideoPanel::TrackedVideoPanel(const std::filesystem::path& video,
                                     const std::filesystem::path& points_jsonl,
                                     std::vector<std::array<int, 3>> triangles)
    : impl_(std::make_unique<Impl>())
{
    impl_->triangles = std::move(triangles);
    if (!impl_->capture.open(video.string(), cv::CAP_FFMPEG))
    {
        throw Error(video.string() + ": cannot open the video");
    }
    const double fps = impl_->capture.get(cv::CAP_PROP_FPS);
    impl_->fps = fps > 0 && std::isfinite(fps) ? fps : 25.0;
    std::ifstream in(points_jsonl);
    if (!in)
    {
        throw Error(points_jsonl.string() + ": cannot read the points file");
    }
    std::string line;
    std::size_t number = 0;
    while (std::getline(in, line))
    {
        ++number;
        if (line.find_first_not_of(" \t\r") == std::string::npos)
        {
            continue;
        }
        try
        {
            const auto j = parse_json(line, points_jsonl, number);
            Impl::Track track;
            track.status = j.value("status", "");
            if (j.contains("vertices") && j["vertices"].is_array())
            {
                for (const auto& p : j["vertices"])
                {
                    track.vertices.emplace_back(p.at(0).get<float>(), p.at(1).get<float>());
                }
            }
            impl_->tracks[j.at("frame").get<long>()] = std::move(track);
        }
        catch (const nlohmann::json::exception& e)
        {
            throw Error(at_file_line(
                points_jsonl, number,
                std::string("expected {\"frame\", \"status\", \"vertices\": [[x, y], ...]}: ") + e.what()));
        }
    }
}

TrackedVideoPanel::~TrackedVideoPanel() = default;
TrackedVideoPanel::TrackedVideoPanel(TrackedVideoPanel&&) noexcept = default;
TrackedVideoPanel& TrackedVideoPanel::operator=(TrackedVideoPanel&&) noexcept = default;

double TrackedVideoPanel::frame_rate() const noexcept
{
    return impl_->fps;
}

cv::Mat TrackedVideoPanel::frame_at(double time_s)
{
    auto& s = *impl_;
    const long wanted = std::max(0L, std::lround(time_s * s.fps));
    cv::Mat next;
    while (!s.ended && s.current < wanted)
    {
        if (!s.capture.read(next) || next.empty())
        {
            s.ended = true;
            break;
        }
        s.frame = next.clone();
        ++s.current;
    }
    if (s.frame.empty())
    {
        throw Error("the side-by-side video has no frames");
    }
    cv::Mat image = s.frame.clone();
    const auto it = s.tracks.find(s.current);
    static const std::vector<cv::Point2f> none;
    draw(image, s.triangles, it == s.tracks.end() ? "" : it->second.status,
         it == s.tracks.end() ? none : it->second.vertices);
    return image;
}

} // namespace facedrive::render
