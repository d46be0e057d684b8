// The tracking overlay: each frame with the tracked Candide-3 wireframe (and, when the eye stage ran, each
// iris: its circle and a cross at its centre, yellow when open, red when the eye is closed) drawn on it and
// the frame's status (tracked / redetected / lost, quality) written in a corner, encoded as H.264 MP4
// (video::VideoSink: libx264, which browsers play) to a temporary file that is renamed onto the target at
// the end, once it reads back with every frame.
#pragma once

#include "candide/model.hpp"
#include "track/frame_source.hpp"
#include "track/iris_locator.hpp"
#include "track/tracker.hpp"
#include "video/video_sink.hpp"

#include <filesystem>
#include <memory>

namespace facedrive::track
{

// Draws the wireframe (when the frame has a shape) and the status line onto `image` (8-bit BGR).
void draw_tracking_overlay(cv::Mat& image, const candide::Model& model, const Frame& frame,
                           const TrackedFrame& tracked, const IrisPair* irises = nullptr);

// Draws the irises found (circle and centre cross; yellow open, red closed) onto `image` (8-bit BGR).
void draw_irises(cv::Mat& image, const IrisPair& irises);

class OverlayVideoWriter
{
public:
    // `frame_rate` of the output (stills: pass e.g. 2 to show each image for half a second).
    OverlayVideoWriter(const std::filesystem::path& target, double frame_rate, const candide::Model& model);

    // Draws onto a copy of frame.bgr and appends it. Frames of another size than the first are scaled.
    // Throws Error when the encoder cannot be opened.
    void write(const Frame& frame, const TrackedFrame& tracked, const IrisPair* irises = nullptr);
    void commit();

    // The last image written (for tests and thumbnails).
    [[nodiscard]] const cv::Mat& last_image() const noexcept { return canvas_; }

private:
    std::filesystem::path target_;
    double frame_rate_;
    const candide::Model& model_;
    std::unique_ptr<video::VideoSink> writer_;
    cv::Size size_;
    cv::Mat canvas_;
    cv::Mat scaled_;
};

} // namespace facedrive::track
