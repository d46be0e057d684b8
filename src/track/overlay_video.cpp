#include "track/overlay_video.hpp"

#include "candide/overlay.hpp"
#include "core/error.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace facedrive::track
{

void draw_irises(cv::Mat& image, const IrisPair& irises)
{
    constexpr int shift = 4; // sub-pixel drawing: coordinates x 16
    const auto fixed = [](float v) { return static_cast<int>(std::lround(v * (1 << shift))); };
    for (const auto& iris : irises)
    {
        if (!iris.found)
        {
            continue;
        }
        const cv::Scalar colour = iris.open ? cv::Scalar(0, 230, 255) : cv::Scalar(0, 0, 255);
        const cv::Point c(fixed(iris.centre_px.x()), fixed(iris.centre_px.y()));
        if (iris.circle_fit && iris.open)
        {
            cv::circle(image, c, fixed(iris.radius_px), colour, 1, cv::LINE_AA, shift);
        }
        const int arm = fixed(iris.open ? 2.5f : 4.0f);
        cv::line(image, c - cv::Point(arm, 0), c + cv::Point(arm, 0), colour, 1, cv::LINE_AA, shift);
        if (iris.open)
        {
            cv::line(image, c - cv::Point(0, arm), c + cv::Point(0, arm), colour, 1, cv::LINE_AA, shift);
        }
    }
}

void draw_tracking_overlay(cv::Mat& image, const candide::Model& model, const Frame& frame,
                           const TrackedFrame& tracked, const IrisPair* irises)
{
    const bool lost = tracked.status == FrameStatus::Lost || tracked.shape.cols() == 0;
    const cv::Scalar colour = lost                                        ? cv::Scalar(0, 0, 255)
                              : tracked.status == FrameStatus::Redetected ? cv::Scalar(0, 200, 255)
                                                                          : cv::Scalar(80, 255, 80);
    if (!lost && tracked.shape.cols() == model.vertex_count())
    {
        candide::draw_wireframe(image, model, tracked.shape, colour, 1);
        if (irises != nullptr)
        {
            draw_irises(image, *irises);
        }
    }
    char text[96];
    std::snprintf(text, sizeof text, "%d %s q=%.2f", frame.index,
                  std::string(to_string(tracked.status)).c_str(), tracked.quality);
    const double font_scale = std::max(0.35, image.cols / 900.0);
    const cv::Point origin(4, static_cast<int>(4 + 22 * font_scale));
    cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, font_scale, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, font_scale, colour, 1, cv::LINE_AA);
}

OverlayVideoWriter::OverlayVideoWriter(const std::filesystem::path& target, double frame_rate,
                                       const candide::Model& model)
    : target_(target), frame_rate_(frame_rate > 0 ? frame_rate : 2.0), model_(model)
{
}

void OverlayVideoWriter::write(const Frame& frame, const TrackedFrame& tracked, const IrisPair* irises)
{
    if (!writer_)
    {
        size_ = frame.bgr.size();
        // H.264 wants even sizes.
        size_.width -= size_.width % 2;
        size_.height -= size_.height % 2;
        writer_ = std::make_unique<video::VideoSink>(
            target_, size_, video::VideoSinkOptions{.frames_per_second = frame_rate_});
    }
    frame.bgr.copyTo(canvas_);
    draw_tracking_overlay(canvas_, model_, frame, tracked, irises);
    if (canvas_.size() != size_)
    {
        cv::resize(canvas_, scaled_, size_, 0, 0, cv::INTER_AREA);
        writer_->write(scaled_);
    }
    else
    {
        writer_->write(canvas_);
    }
}

void OverlayVideoWriter::commit()
{
    if (!writer_)
    {
        throw Error("no frames were written to " + target_.string());
    }
    writer_->finish(); // reads the file back before renaming it onto the target
}

} // namespace facedrive::track
