#include "render/player.hpp"

#include "afm/gltf_animation.hpp"
#include "core/error.hpp"
#include "core/slot_pipe.hpp"
#include "render/mesh_renderer.hpp"
#include "video/video_sink.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

namespace facedrive::render
{

namespace
{

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

void check_sequence(const mpeg4::FapSequence& sequence)
{
    if (sequence.frames.empty())
    {
        throw Error("the FAP stream '" + sequence.name + "' has no frames");
    }
    if (!(sequence.frame_rate > 0.0))
    {
        throw Error("the FAP stream '" + sequence.name + "' has a non-positive frame rate");
    }
}

// The head image beside the left panel scaled to the same height, cropped to even sizes for H.264; the
// buffers are sized at the first frame and reused.
class SideBySide
{
public:
    const cv::Mat& compose(const cv::Mat& left, const cv::Mat& head)
    {
        if (left.empty())
        {
            return head;
        }
        const cv::Mat* source = &left;
        if (left.type() != head.type())
        {
            cv::cvtColor(left, colour_, cv::COLOR_GRAY2BGR);
            source = &colour_;
        }
        const double scale = static_cast<double>(head.rows) / left.rows;
        const cv::Size scaled_size(std::max(1, static_cast<int>(left.cols * scale + 0.5)), head.rows);
        cv::resize(*source, scaled_, scaled_size, 0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
        canvas_.create(head.rows & ~1, (scaled_.cols + head.cols) & ~1, head.type());
        const int rows = canvas_.rows;
        const int left_cols = std::min(scaled_.cols, canvas_.cols);
        scaled_(cv::Rect(0, 0, left_cols, rows)).copyTo(canvas_(cv::Rect(0, 0, left_cols, rows)));
        const int head_cols = canvas_.cols - left_cols;
        head(cv::Rect(0, 0, head_cols, rows)).copyTo(canvas_(cv::Rect(left_cols, 0, head_cols, rows)));
        return canvas_;
    }

private:
    cv::Mat colour_, scaled_, canvas_;
};

// One rendered head frame on its way from the renderer to the video encoder.
struct RenderedFrame
{
    std::size_t index = 0;
    cv::Mat head;
};

// Evenly spaced frames tiled 4 per row, each labelled with its frame number and time.
class ContactSheet
{
public:
    ContactSheet(std::size_t frames, int wanted)
    {
        const std::size_t count =
            std::min<std::size_t>(frames, static_cast<std::size_t>(std::max(wanted, 0)));
        for (std::size_t i = 0; i < count; ++i)
        {
            picks_.push_back(count == 1 ? 0 : i * (frames - 1) / (count - 1));
        }
    }
    void offer(std::size_t k, double time_s, const cv::Mat& image)
    {
        if (std::find(picks_.begin(), picks_.end(), k) == picks_.end())
        {
            return;
        }
        cv::Mat tile;
        const double scale = 320.0 / image.rows;
        cv::resize(image, tile, cv::Size(static_cast<int>(image.cols * scale), 320), 0, 0, cv::INTER_AREA);
        char label[64];
        std::snprintf(label, sizeof label, "frame %zu  %.2f s", k, time_s);
        cv::putText(tile, label, cv::Point(8, 312), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255),
                    1, cv::LINE_AA);
        tiles_.push_back(tile);
    }
    void write(const std::filesystem::path& path) const
    {
        if (tiles_.empty())
        {
            return;
        }
        constexpr int columns = 4;
        const int rows = static_cast<int>((tiles_.size() + columns - 1) / columns);
        cv::Mat sheet(rows * tiles_[0].rows, columns * tiles_[0].cols, CV_8UC3, cv::Scalar(20, 20, 20));
        for (std::size_t i = 0; i < tiles_.size(); ++i)
        {
            const int r = static_cast<int>(i) / columns;
            const int c = static_cast<int>(i) % columns;
            tiles_[i].copyTo(
                sheet(cv::Rect(c * tiles_[0].cols, r * tiles_[0].rows, tiles_[0].cols, tiles_[0].rows)));
        }
        write_image(path, sheet);
    }

private:
    std::vector<std::size_t> picks_;
    std::vector<cv::Mat> tiles_;
};

} // namespace

void set_model_eye_texture(MeshRenderer& renderer, const afm::FaceModel& model)
{
    if (model.eye_texture.empty())
    {
        return;
    }
    const cv::Mat texture = cv::imdecode(model.eye_texture, cv::IMREAD_COLOR);
    if (texture.empty())
    {
        throw Error("the face model's eye texture is not an image OpenCV can decode");
    }
    std::vector<std::uint32_t> eyes = model.left_eye.vertices;
    eyes.insert(eyes.end(), model.right_eye.vertices.begin(), model.right_eye.vertices.end());
    renderer.set_eye_texture(texture, eyes);
}

bool is_video_path(const std::filesystem::path& out)
{
    auto ext = out.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov";
}

Camera player_camera(const afm::FaceModel& model, int width, int height)
{
    Eigen::AlignedBox3f box;
    if (model.fdp_positions.size() >= 4)
    {
        for (const auto& [name, p] : model.fdp_positions)
        {
            box.extend(p);
        }
        const Eigen::Vector3f centre = box.center();
        const Eigen::Vector3f half = box.sizes() * 0.5f * 1.35f;
        box = Eigen::AlignedBox3f(centre - half, centre + half);
    }
    else
    {
        for (Eigen::Index i = 0; i < model.neutral.positions.cols(); ++i)
        {
            box.extend(Eigen::Vector3f(model.neutral.positions.col(i)));
        }
    }
    return frame_face(box, width, height, 0.9f);
}

PlayReport play_fap_sequence(const afm::FaceModel& model, const mpeg4::FapSequence& sequence,
                             const std::filesystem::path& out, const PlayOptions& options)
{
    check_sequence(sequence);
    PlayReport report;
    report.frame_rate = sequence.frame_rate;

    RenderOptions render_options;
    render_options.width = options.width;
    render_options.height = options.height;
    render_options.supersample = options.supersample;
    render_options.smooth_edges = options.smooth_edges;
    render_options.hidden_parts = model.hidden_parts;
    render_options.strand_parts = model.strand_parts;
    render_options.strand_opacity = afm::strand_part_opacity;
    MeshRenderer renderer(render_options);
    renderer.set_mesh(model.neutral);
    set_model_eye_texture(renderer, model);
    renderer.set_camera(player_camera(model, options.width, options.height));

    afm::FapBlender blender(model, options.blend);
    afm::FramePose pose;
    Eigen::Matrix3Xf positions;
    Eigen::Matrix3Xf normals;
    const bool video = is_video_path(out);
    std::unique_ptr<video::VideoSink> sink;
    if (!video)
    {
        std::filesystem::create_directories(out);
    }
    const std::size_t n = sequence.frames.size();
    ContactSheet sheet(n, options.contact_sheet.empty() ? 0 : options.contact_sheet_frames);
    SideBySide side_by_side;
    // Renders frame `k` (blend, upload, draw, read back) into `head`.
    auto render_frame = [&](std::size_t k, cv::Mat& head)
    {
        auto t0 = Clock::now();
        blender.pose(sequence.frames[k], pose);
        blender.apply_local(pose, positions, &normals);
        renderer.set_model_matrix(blender.head_transform(pose).matrix());
        report.blend_seconds += seconds_since(t0);
        t0 = Clock::now();
        renderer.update_positions(positions, model.neutral.normals.cols() != 0 ? &normals : nullptr);
        renderer.render(head);
        report.render_seconds += seconds_since(t0);
    };
    // Composes frame `k` and writes it (video encoder or PNG).
    auto write_frame = [&](std::size_t k, const cv::Mat& head)
    {
        const auto t0 = Clock::now();
        const double time_s = static_cast<double>(k) / sequence.frame_rate;
        const cv::Mat& image =
            options.left_panel ? side_by_side.compose(options.left_panel(k, time_s), head) : head;
        sheet.offer(k, time_s, image);
        if (video)
        {
            if (!sink)
            {
                sink = std::make_unique<video::VideoSink>(
                    out, image.size(), video::VideoSinkOptions{.frames_per_second = sequence.frame_rate});
                report.codec = sink->codec();
            }
            sink->write(image);
        }
        else
        {
            char name[32];
            std::snprintf(name, sizeof name, "frame_%05zu.png", k);
            write_image(out / name, image);
        }
        report.write_seconds += seconds_since(t0);
        ++report.frames;
        report_progress(options.progress, "render", k + 1, n);
    };
    if (options.pipelined)
    {
        // The renderer (its GL context) stays on this thread; composing and encoding run beside it.
        SlotPipe<RenderedFrame> pipe;
        run_beside(
            pipe,
            [&]
            {
                while (RenderedFrame* frame = pipe.take_ready())
                {
                    write_frame(frame->index, frame->head);
                    pipe.give_back(frame);
                }
            },
            [&]
            {
                for (std::size_t k = 0; k < n; ++k)
                {
                    RenderedFrame* frame = pipe.take_free();
                    if (frame == nullptr)
                    {
                        break; // the writer failed
                    }
                    frame->index = k;
                    render_frame(k, frame->head);
                    pipe.push_ready(frame);
                }
                pipe.end();
            });
    }
    else
    {
        cv::Mat head;
        for (std::size_t k = 0; k < n; ++k)
        {
            render_frame(k, head);
            write_frame(k, head);
        }
    }
    if (sink)
    {
        sink->finish();
    }
    if (!options.contact_sheet.empty())
    {
        sheet.write(options.contact_sheet);
    }
    report.missing_faps = blender.missing_faps();
    return report;
}

PlayReport export_fap_animation(const afm::FaceModel& model, const mpeg4::FapSequence& sequence,
                                const std::filesystem::path& out_glb, const afm::BlendOptions& blend)
{
    check_sequence(sequence);
    PlayReport report;
    report.frame_rate = sequence.frame_rate;
    afm::FapBlender blender(model, blend);
    afm::FaceAnimation animation;
    animation.frame_rate = sequence.frame_rate;
    const auto t0 = Clock::now();
    for (const auto& frame : sequence.frames)
    {
        animation.poses.push_back(blender.pose(frame));
    }
    report.blend_seconds = seconds_since(t0);
    afm::write_animated_glb(out_glb, model, animation);
    report.frames = animation.poses.size();
    report.missing_faps = blender.missing_faps();
    return report;
}

} // namespace facedrive::render
