// The Tracker class template (included by track/tracker.hpp).
#pragma once

#include "track/tracker.hpp"

namespace facedrive::track
{

template <ShapeFitter Fitter, FaceFinder Detector>
class Tracker
{
public:
    Tracker(Fitter& fitter, const Detector& detector, TrackerOptions options = {})
        : fitter_(fitter), detector_(detector), options_(options)
    {
    }

    // Processes one frame (both grey buffers of the same image). `independent` (stills) ignores the
    // previous frame. The result stays valid until the next call.
    const TrackedFrame& process(const cv::Mat& gray_u8, const cv::Mat& gray_f32, bool independent = false)
    {
        result_.status = FrameStatus::Lost;
        result_.quality = 0;
        result_.iterations = 0;
        result_.detection.reset();
        image_size_ = gray_u8.size();
        if (independent)
        {
            state_ = TrackState::Searching;
        }

        const bool restart = options_.redetect_every > 0 && since_detection_ >= options_.redetect_every;
        if (state_ == TrackState::Tracking && !restart)
        {
            fitter_.fit_from_shape(gray_f32, last_shape_, attempt_);
            if (accept(attempt_, FrameStatus::Tracked, std::nullopt))
            {
                return result_;
            }
        }
        if (state_ != TrackState::Searching && search(gray_u8, gray_f32, true))
        {
            return result_;
        }
        if (search(gray_u8, gray_f32, false))
        {
            return result_;
        }
        // Lost, and no detection gave a fit: start from the last accepted shape. The frontal detector
        // misses a turned head, and a fit from its box starts frontal; the last good fit is already turned.
        if (state_ == TrackState::Lost && options_.resume_from_last && last_shape_.cols() > 0)
        {
            fitter_.fit_from_shape(gray_f32, last_shape_, attempt_);
            if (accept(attempt_, FrameStatus::Tracked, std::nullopt))
            {
                return result_;
            }
        }
        result_.shape.resize(2, 0);
        if (state_ != TrackState::Searching)
        {
            state_ = TrackState::Lost;
        }
        return result_;
    }

    [[nodiscard]] TrackState state() const noexcept { return state_; }
    [[nodiscard]] const TrackerOptions& options() const noexcept { return options_; }
    void reset()
    {
        state_ = TrackState::Searching;
        last_shape_.resize(2, 0);
    }

private:
    // Detects (near the last face box, or in the whole frame) and fits from the largest boxes.
    bool search(const cv::Mat& gray_u8, const cv::Mat& gray_f32, bool near)
    {
        const std::vector<cv::Rect> boxes =
            near ? detector_.detect_near(gray_u8, last_box_, options_.near_margin)
                 : detector_.detect(gray_u8);
        const int tries = std::min<int>(options_.boxes_tried, static_cast<int>(boxes.size()));
        for (int i = 0; i < tries; ++i)
        {
            fitter_.fit_from_box(gray_f32, boxes[static_cast<std::size_t>(i)], attempt_);
            if (accept(attempt_, FrameStatus::Redetected, boxes[static_cast<std::size_t>(i)]))
            {
                return true;
            }
        }
        return false;
    }

    bool accept(FitOutcome& fit, FrameStatus status, std::optional<cv::Rect> box)
    {
        result_.iterations += fit.iterations;
        const bool good = fit.converged && fit.quality >= options_.min_quality &&
                          plausible_shape(fit.shape, image_size_, options_);
        if (!good)
        {
            result_.quality = std::max(result_.quality, fit.converged ? fit.quality : 0.0);
            return false;
        }
        result_.status = status;
        result_.quality = fit.quality;
        result_.detection = box;
        std::swap(result_.shape, fit.shape);
        last_shape_ = result_.shape;
        last_box_ = shape_bounds(last_shape_);
        since_detection_ = status == FrameStatus::Redetected ? 0 : since_detection_ + 1;
        state_ = TrackState::Tracking;
        return true;
    }

    Fitter& fitter_;
    const Detector& detector_;
    TrackerOptions options_;
    TrackState state_ = TrackState::Searching;
    TrackedFrame result_;
    FitOutcome attempt_; // the fitter's output, swapped into result_ when accepted (buffers recycled)
    Eigen::Matrix2Xf last_shape_;
    cv::Rect last_box_;
    cv::Size image_size_;
    int since_detection_ = 0;
};

} // namespace facedrive::track
