#include "track/frame_source.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace facedrive::track
{
namespace
{
double now_s()
{
    using clock = std::chrono::steady_clock;
    return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

std::optional<int> camera_index(const std::string& spec)
{
    constexpr std::string_view prefix = "camera:";
    if (spec.rfind(prefix, 0) != 0)
    {
        return std::nullopt;
    }
    int index = -1;
    const char* first = spec.data() + prefix.size();
    const char* last = spec.data() + spec.size();
    const auto [end, ec] = std::from_chars(first, last, index);
    if (ec != std::errc() || end != last || index < 0)
    {
        throw Error("input " + spec + ": expected camera:N with N a camera number (0, 1, ...)");
    }
    return index;
}
} // namespace

bool is_image_file(const std::filesystem::path& path)
{
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    static const char* const known[] = {".png", ".jpg", ".jpeg", ".bmp", ".pgm",
                                        ".ppm", ".tif", ".tiff", ".webp"};
    return std::any_of(std::begin(known), std::end(known), [&](const char* k) { return ext == k; });
}

FrameSource::FrameSource(const std::string& spec) : spec_(spec)
{
    namespace fs = std::filesystem;
    if (const auto camera = camera_index(spec))
    {
        kind_ = SourceKind::Camera;
        if (!capture_.open(*camera))
        {
            throw Error("input " + spec + ": cannot open camera " + std::to_string(*camera));
        }
        const double fps = capture_.get(cv::CAP_PROP_FPS);
        frame_rate_ = std::isfinite(fps) && fps > 0 ? fps : 25.0;
        camera_start_s_ = now_s();
        return;
    }
    if (!fs::exists(spec))
    {
        throw Error("input " + spec +
                    ": no such file or folder (expected a video, an image, a folder of "
                    "images or camera:N)");
    }
    if (fs::is_directory(spec))
    {
        kind_ = SourceKind::ImageFolder;
        for (const auto& entry : fs::directory_iterator(spec))
        {
            if (entry.is_regular_file() && is_image_file(entry.path()))
            {
                images_.push_back(entry.path());
            }
        }
        std::sort(images_.begin(), images_.end());
        if (images_.empty())
        {
            throw Error("input " + spec +
                        ": the folder holds no images (png, jpg, bmp, pgm, ppm, tif, webp)");
        }
        count_hint_ = images_.size();
        return;
    }
    if (is_image_file(spec))
    {
        kind_ = SourceKind::Image;
        images_.push_back(spec);
        count_hint_ = 1;
        return;
    }
    kind_ = SourceKind::Video;
    // FFmpeg only: with CAP_ANY a file FFmpeg refuses goes on to the other back ends, and gPhoto2's
    // camera autodetection scans the USB bus (slow, and it leaks in plugins it unloads).
    if (!capture_.open(spec, cv::CAP_FFMPEG))
    {
        throw Error("input " + spec + ": FFmpeg (through OpenCV) cannot open it as a video");
    }
    const double fps = capture_.get(cv::CAP_PROP_FPS);
    frame_rate_ = std::isfinite(fps) && fps > 0 && fps < 1000 ? fps : 25.0;
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    count_hint_ = std::isfinite(count) && count > 0 ? static_cast<std::size_t>(count) : 0;
}

void FrameSource::note_timestamp_gap()
{
    const double position_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    if (!std::isfinite(position_ms))
    {
        return;
    }
    if (last_position_ms_ >= 0)
    {
        const double frames = (position_ms - last_position_ms_) * frame_rate_ / 1000.0;
        if (frames > 1.5 && frames < 1e7)
        {
            missing_frames_ += static_cast<std::size_t>(std::lround(frames)) - 1;
        }
    }
    last_position_ms_ = position_ms;
}

void FrameSource::convert(Frame& frame) const
{
    if (frame.bgr.channels() == 1)
    {
        frame.bgr.copyTo(frame.gray_u8);
        cv::cvtColor(frame.gray_u8, frame.bgr, cv::COLOR_GRAY2BGR);
    }
    else if (frame.bgr.channels() == 4)
    {
        cv::cvtColor(frame.bgr, frame.bgr, cv::COLOR_BGRA2BGR);
        cv::cvtColor(frame.bgr, frame.gray_u8, cv::COLOR_BGR2GRAY);
    }
    else
    {
        cv::cvtColor(frame.bgr, frame.gray_u8, cv::COLOR_BGR2GRAY);
    }
    frame.gray_u8.convertTo(frame.gray_f32, CV_32F);
}

namespace
{
constexpr int max_undecodable_run = 25; // consecutive frames a damaged video may fail to decode
} // namespace

bool FrameSource::next(Frame& frame)
{
    if (kind_ == SourceKind::Image || kind_ == SourceKind::ImageFolder)
    {
        if (next_image_ >= images_.size())
        {
            return false;
        }
        const auto& path = images_[next_image_++];
        frame.bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
        if (frame.bgr.empty())
        {
            throw Error(path.string() + ": OpenCV cannot read this image");
        }
        frame.source = path.filename().string();
        frame.time_s.reset();
    }
    else
    {
        // A frame the decoder cannot decode fails read(); the next ones may still decode (the gap in
        // their timestamps then counts what was skipped). Give up after a run of failures: the end.
        bool decoded = capture_.read(frame.bgr) && !frame.bgr.empty();
        for (int retry = 0; !decoded && kind_ == SourceKind::Video && retry < max_undecodable_run; ++retry)
        {
            decoded = capture_.read(frame.bgr) && !frame.bgr.empty();
        }
        if (!decoded)
        {
            // Container counts are approximate (by duration for some formats): only a clear shortfall
            // counts as a damaged file.
            const auto delivered = static_cast<std::size_t>(next_index_) + missing_frames_;
            ended_early_ = kind_ == SourceKind::Video && count_hint_ > 0 &&
                           delivered + std::max<std::size_t>(2, count_hint_ / 50) < count_hint_;
            return false;
        }
        if (kind_ == SourceKind::Video)
        {
            note_timestamp_gap();
        }
        frame.source.reset();
        frame.time_s = kind_ == SourceKind::Camera ? now_s() - camera_start_s_ : next_index_ / frame_rate_;
    }
    if (frame.bgr.depth() != CV_8U)
    {
        throw Error("input " + spec_ + ": frame " + std::to_string(next_index_) + " is not 8-bit");
    }
    frame.index = next_index_++;
    convert(frame);
    return true;
}

} // namespace facedrive::track
