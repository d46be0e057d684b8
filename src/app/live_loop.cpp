#include "app/live_loop.hpp"

#include "afm/blend.hpp"
#include "afm/gltf_io.hpp"
#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/error.hpp"
#include "core/slot_pipe.hpp"
#include "detect/face_detector.hpp"
#include "render/mesh_renderer.hpp"
#include "render/player.hpp"
#include "track/aam_fitter.hpp"
#include "track/fap_encoder.hpp"
#include "track/frame_source.hpp"
#include "track/overlay_video.hpp"
#include "track/track_run.hpp"
#include "track/tracker.hpp"
#include "video/video_sink.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <thread>

namespace facedrive::app
{
namespace
{
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point& start)
{
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - start).count();
    start = now;
    return s;
}

// Whether the run shows or writes images (else it only tracks, e.g. for LiveOptions::on_faps).
bool draws(const LiveOptions& options)
{
    return options.out.has_value() || static_cast<bool>(options.show);
}

// What the tracking stage hands to the animation stage for one frame.
struct TrackedPacket
{
    cv::Mat panel; // the frame with the wireframe and status drawn on it
    mpeg4::FapFrame faps;
    track::FrameStatus status = track::FrameStatus::Lost;
    double decode_s = 0, fit_s = 0, encode_s = 0, overlay_s = 0;
};

// Decode, fit, encode, overlay: everything that needs only the frame.
class TrackStage
{
public:
    TrackStage(const LiveOptions& options, const aam::AamModel& aam, const candide::Model& candide,
               const candide::FdpMap& fdp_map, track::FrameSource& source)
        : options_(options), candide_(candide), source_(source), fitter_(aam), tracker_(fitter_, detector_),
          encoder_(candide, fdp_map, encoder_options(options, source)),
          frame_rate_(source.frame_rate() > 0 ? source.frame_rate() : 25.0)
    {
        // Before the first good fit (and while lost before it) the head stays neutral.
        for (int fap = 3; fap <= mpeg4::fap_count; ++fap)
        {
            held_.mask.set(static_cast<std::size_t>(fap - 1),
                           encoder_.observable_faps().test(static_cast<std::size_t>(fap - 1)));
        }
    }

    // Fills `packet` from the next frame; false at the end of the input or after max_frames.
    bool next(TrackedPacket& packet)
    {
        if (options_.max_frames > 0 && frames_ >= options_.max_frames)
        {
            return false;
        }
        if (options_.realtime && source_.frame_rate() > 0 && !is_camera_input(options_.input))
        {
            if (frames_ == 0)
            {
                paced_start_ = Clock::now();
            }
            std::this_thread::sleep_until(paced_start_ +
                                          std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(frames_ / source_.frame_rate())));
        }
        auto t = Clock::now();
        if (!source_.next(frame_))
        {
            return false;
        }
        const double capture_time_ms =
            std::chrono::duration<double, std::milli>(std::chrono::system_clock::now().time_since_epoch())
                .count();
        ++frames_;
        packet.decode_s = seconds_since(t);
        const track::TrackedFrame& tracked = tracker_.process(frame_.gray_u8, frame_.gray_f32);
        packet.fit_s = seconds_since(t);
        packet.status = tracked.status;
        if (tracked.status != track::FrameStatus::Lost && tracked.shape.cols() > 0)
        {
            if (options_.neutral_first && !has_neutral_)
            {
                encoder_.set_neutral(tracked.shape);
                has_neutral_ = true;
            }
            held_ = encoder_.encode(tracked.shape, frame_.index);
        }
        held_.frame_number = frame_.index; // lost frames hold the last values
        packet.faps = held_;
        if (options_.on_faps)
        {
            options_.on_faps(LiveFapFrame{held_, tracked.status, capture_time_ms,
                                          frame_.time_s.value_or(frame_.index / frame_rate_)});
        }
        packet.encode_s = seconds_since(t);
        if (draws(options_))
        {
            frame_.bgr.copyTo(packet.panel);
            track::draw_tracking_overlay(packet.panel, candide_, frame_, tracked);
        }
        packet.overlay_s = seconds_since(t);
        return true;
    }

private:
    static track::FapEncoderOptions encoder_options(const LiveOptions& options,
                                                    const track::FrameSource& source)
    {
        track::FapEncoderOptions o = track::load_fap_encoder_options();
        o.frame_rate = source.frame_rate() > 0 ? source.frame_rate() : 25.0;
        o.filter = options.filter;
        return o;
    }

    const LiveOptions& options_;
    const candide::Model& candide_;
    track::FrameSource& source_;
    const detect::FaceDetector detector_;
    track::AamShapeFitter fitter_;
    track::Tracker<track::AamShapeFitter, detect::FaceDetector> tracker_;
    track::FapEncoder encoder_;
    track::Frame frame_;
    mpeg4::FapFrame held_;
    double frame_rate_;
    bool has_neutral_ = false;
    std::size_t frames_ = 0;
    Clock::time_point paced_start_;
};

// Blend, render, compose, write/show: everything that needs the GL context (kept on the calling thread).
class AnimateStage
{
public:
    AnimateStage(const LiveOptions& options, const afm::FaceModel& head, double frame_rate)
        : options_(options), head_(head), blender_(head), frame_rate_(frame_rate)
    {
    }

    // False when the show callback asked to stop.
    bool consume(const TrackedPacket& packet, LiveReport& report)
    {
        if (!draws(options_))
        {
            count(packet, report);
            return true;
        }
        if (!renderer_)
        {
            start(packet.panel.size(), report);
        }
        auto t = Clock::now();
        blender_.pose(packet.faps, pose_);
        blender_.apply_local(pose_, positions_, &normals_);
        renderer_->set_model_matrix(blender_.head_transform(pose_).matrix());
        report.stages.blend += seconds_since(t);
        renderer_->update_positions(positions_, head_.neutral.normals.cols() != 0 ? &normals_ : nullptr);
        renderer_->render(head_image_);
        report.stages.render += seconds_since(t);
        compose(packet.panel, head_image_);
        report.stages.compose += seconds_since(t) + packet.overlay_s;
        if (sink_)
        {
            sink_->write(canvas_);
            report.stages.write += seconds_since(t);
        }
        bool go_on = true;
        if (options_.show)
        {
            go_on = options_.show(canvas_);
            report.stages.show += seconds_since(t);
        }
        count(packet, report);
        return go_on;
    }

    void finish(LiveReport& report)
    {
        if (sink_)
        {
            auto t = Clock::now();
            sink_->finish();
            report.stages.write += seconds_since(t);
        }
        report.missing_faps = blender_.missing_faps();
    }

private:
    static void count(const TrackedPacket& packet, LiveReport& report)
    {
        report.stages.decode += packet.decode_s;
        report.stages.fit += packet.fit_s;
        report.stages.encode += packet.encode_s;
        ++report.frames;
        report.tracked += packet.status == track::FrameStatus::Tracked ? 1 : 0;
        report.redetected += packet.status == track::FrameStatus::Redetected ? 1 : 0;
        report.lost += packet.status == track::FrameStatus::Lost ? 1 : 0;
    }

    // Sizes are known at the first frame: the head panel (square at the input's height unless given),
    // the left panel scaled to its height, the whole image cropped to even sizes for H.264.
    void start(const cv::Size& input, LiveReport& report)
    {
        head_size_ =
            options_.head_size.area() > 0 ? options_.head_size : cv::Size(input.height, input.height);
        render::RenderOptions render_options;
        render_options.width = head_size_.width;
        render_options.height = head_size_.height;
        render_options.supersample = options_.supersample;
        render_options.hidden_parts = head_.hidden_parts;
        render_options.strand_parts = head_.strand_parts;
        render_options.strand_opacity = afm::strand_part_opacity;
        renderer_ = std::make_unique<render::MeshRenderer>(render_options);
        renderer_->set_mesh(head_.neutral);
        renderer_->set_camera(render::player_camera(head_, head_size_.width, head_size_.height));
        left_size_ = input.height == head_size_.height
                         ? input
                         : cv::Size(std::max(1, static_cast<int>(std::lround(
                                                    input.width * double(head_size_.height) / input.height))),
                                    head_size_.height);
        canvas_.create((head_size_.height) & ~1, (left_size_.width + head_size_.width) & ~1, CV_8UC3);
        report.image_size = canvas_.size();
        if (options_.out)
        {
            sink_ = std::make_unique<video::VideoSink>(
                *options_.out, canvas_.size(), video::VideoSinkOptions{.frames_per_second = frame_rate_});
            report.codec = sink_->codec();
        }
    }

    void compose(const cv::Mat& panel, const cv::Mat& head_image)
    {
        const cv::Mat* left = &panel;
        if (panel.size() != left_size_)
        {
            cv::resize(panel, scaled_, left_size_, 0, 0,
                       left_size_.height < panel.rows ? cv::INTER_AREA : cv::INTER_LINEAR);
            left = &scaled_;
        }
        const int rows = canvas_.rows;
        const int left_cols = std::min(left_size_.width, canvas_.cols);
        (*left)(cv::Rect(0, 0, left_cols, rows)).copyTo(canvas_(cv::Rect(0, 0, left_cols, rows)));
        const int head_cols = canvas_.cols - left_cols;
        if (head_cols > 0)
        {
            head_image(cv::Rect(0, 0, head_cols, rows))
                .copyTo(canvas_(cv::Rect(left_cols, 0, head_cols, rows)));
        }
    }

    const LiveOptions& options_;
    const afm::FaceModel& head_;
    afm::FapBlender blender_;
    double frame_rate_;
    afm::FramePose pose_;
    Eigen::Matrix3Xf positions_, normals_;
    std::unique_ptr<render::MeshRenderer> renderer_;
    std::unique_ptr<video::VideoSink> sink_;
    cv::Size head_size_, left_size_;
    cv::Mat canvas_, scaled_, head_image_;
};

// The packets passed between the two threads (a fixed pool: nothing is allocated per frame once the
// buffers have their sizes).
using PacketPipe = SlotPipe<TrackedPacket>;

bool stop_requested(const LiveOptions& options)
{
    return options.stop != nullptr && options.stop->load();
}

void run_sequential(TrackStage& tracking, AnimateStage& animation, const LiveOptions& options,
                    LiveReport& report, std::size_t total)
{
    TrackedPacket packet;
    while (!stop_requested(options) && tracking.next(packet))
    {
        const bool go_on = animation.consume(packet, report);
        report_progress(options.progress, "live", report.frames, std::max(total, report.frames));
        if (!go_on)
        {
            break;
        }
    }
}

void run_pipelined(TrackStage& tracking, AnimateStage& animation, const LiveOptions& options,
                   LiveReport& report, std::size_t total)
{
    PacketPipe pipe;
    run_beside(
        pipe,
        [&]
        {
            while (!stop_requested(options))
            {
                TrackedPacket* packet = pipe.take_free();
                if (packet == nullptr || !tracking.next(*packet))
                {
                    break;
                }
                pipe.push_ready(packet);
            }
            pipe.end();
        },
        [&]
        {
            while (TrackedPacket* packet = pipe.take_ready())
            {
                const bool go_on = animation.consume(*packet, report);
                pipe.give_back(packet);
                report_progress(options.progress, "live", report.frames, std::max(total, report.frames));
                if (!go_on)
                {
                    break;
                }
            }
            pipe.close();
        });
}

} // namespace

bool is_camera_input(const std::string& input)
{
    return input.rfind("camera:", 0) == 0;
}

LiveReport run_live(const LiveOptions& options)
{
    if (options.supersample < 1 || options.supersample > 4)
    {
        throw Error("--supersample: expected 1 to 4, got " + std::to_string(options.supersample));
    }
    track::FrameSource source(options.input); // first: a bad input fails before the models load
    if (source.independent_frames())
    {
        throw Error("--input " + options.input + ": live needs a video file or camera:N, not still images");
    }
    const track::TrackingModels models = track::load_tracking_models(options.model);
    const afm::FaceModel head = afm::read_face_model_glb(options.head);

    LiveReport report;
    report.frame_rate = source.frame_rate() > 0 ? source.frame_rate() : 25.0;
    report.pipelined = options.pipelined;
    std::size_t total = source.frame_count_hint();
    if (options.max_frames > 0 && (total == 0 || total > options.max_frames))
    {
        total = options.max_frames;
    }
    TrackStage tracking(options, models.aam, models.candide, models.fdp_map, source);
    AnimateStage animation(options, head, report.frame_rate);
    const auto start = Clock::now(); // the frame loop only: loading the models is not part of the rate
    const std::clock_t cpu_start = std::clock();
    if (options.pipelined)
    {
        run_pipelined(tracking, animation, options, report, total);
    }
    else
    {
        run_sequential(tracking, animation, options, report, total);
    }
    if (report.frames == 0)
    {
        throw Error("--input " + options.input + ": no frame could be read");
    }
    const bool asked_to_stop =
        stop_requested(options) || (options.max_frames > 0 && report.frames >= options.max_frames);
    report.input_ended_early = !asked_to_stop && source.ended_early();
    report.missing_frames = source.missing_frames();
    animation.finish(report);
    report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    report.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    return report;
}

} // namespace facedrive::app
