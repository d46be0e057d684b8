#include "aam/inspect.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace facedrive::aam
{
namespace
{

// A normalised texture (zero mean, unit sd) as an 8-bit frame image, zoomed.
cv::Mat texture_image(const WarpTable& table, const Eigen::VectorXf& texture, int zoom)
{
    Eigen::VectorXf grey = (texture.array() * 45.0f + 128.0f).cwiseMax(0.0f).cwiseMin(255.0f);
    cv::Mat image = to_frame_image(table, grey.data(), 0.0f);
    cv::Mat out;
    image.convertTo(out, CV_8U);
    cv::resize(out, out, cv::Size(), zoom, zoom, cv::INTER_NEAREST);
    cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
    return out;
}

void draw_wireframe(cv::Mat& canvas, const Eigen::Matrix2Xf& shape, const std::vector<Triangle>& triangles,
                    const Eigen::Vector2f& offset, float zoom, const cv::Scalar& colour)
{
    auto point = [&](int v)
    {
        const Eigen::Vector2f p = (shape.col(v) + offset) * zoom;
        return cv::Point(static_cast<int>(std::lround(p.x() * 16)),
                         static_cast<int>(std::lround(p.y() * 16)));
    };
    for (const Triangle& t : triangles)
    {
        for (int k = 0; k < 3; ++k)
        {
            cv::line(canvas, point(t[k]), point(t[(k + 1) % 3]), colour, 1, cv::LINE_AA, 4);
        }
    }
}

void label(cv::Mat& canvas, const std::string& text)
{
    cv::putText(canvas, text, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 200, 255), 1,
                cv::LINE_AA);
}

std::filesystem::path write_png(const std::filesystem::path& dir, const std::string& name,
                                const cv::Mat& image)
{
    const auto path = dir / name;
    AtomicOutput out(path);
    if (!cv::imwrite(out.temp_path().string(), image))
    {
        throw Error("cannot write " + path.string());
    }
    out.commit();
    return path;
}

cv::Mat side_by_side(const std::vector<cv::Mat>& panels)
{
    cv::Mat out;
    cv::hconcat(panels, out);
    return out;
}

} // namespace

std::vector<std::filesystem::path> write_inspection(const AamModel& model, const std::filesystem::path& dir,
                                                    const InspectOptions& options)
{
    std::filesystem::create_directories(dir);
    std::vector<std::filesystem::path> written;
    for (std::size_t l = 0; l < model.levels.size(); ++l)
    {
        const AamLevel& level = model.levels[l];
        const std::string prefix = "level" + std::to_string(l) + "_";
        const int zoom = options.zoom << l; // every level drawn at the same size
        const cv::Mat mean = texture_image(level.warp, level.appearance.mean, zoom);
        written.push_back(write_png(dir, prefix + "mean_appearance.png", mean));

        // Shape modes: the mean mesh (grey) and the mode at -3 sigma (left, red) / +3 sigma (right, green).
        const float fz = static_cast<float>(zoom);
        for (int k = 0; k < level.shape.mode_count(); ++k)
        {
            std::vector<cv::Mat> panels;
            for (const float sigmas : {-3.0f, 3.0f})
            {
                cv::Mat canvas = mean * 0.5;
                Eigen::VectorXf p = Eigen::VectorXf::Zero(level.shape.mode_count());
                p(k) = sigmas * std::sqrt(level.shape.variances(k));
                draw_wireframe(canvas, level.shape.mean, level.shape.triangles, level.warp.origin, fz,
                               cv::Scalar(140, 140, 140));
                draw_wireframe(canvas, level.shape.instance(Similarity{}, p), level.shape.triangles,
                               level.warp.origin, fz,
                               sigmas < 0 ? cv::Scalar(60, 60, 255) : cv::Scalar(60, 255, 60));
                char text[64];
                std::snprintf(text, sizeof text, "shape mode %d  %+.0f sd", k, sigmas);
                label(canvas, text);
                panels.push_back(canvas);
            }
            written.push_back(
                write_png(dir, prefix + "shape_mode_" + std::to_string(k) + ".png", side_by_side(panels)));
        }

        // Appearance modes: A0 - 3 sigma A_i | A_i itself (contrast-stretched) | A0 + 3 sigma A_i.
        const int modes = std::min(options.appearance_modes, level.appearance.mode_count());
        for (int i = 0; i < modes; ++i)
        {
            const Eigen::VectorXf mode = level.appearance.modes.col(i);
            const float sd = std::sqrt(level.appearance.variances(i));
            const float stretch =
                1.0f / std::max(1e-6f, std::sqrt(mode.squaredNorm() / static_cast<float>(mode.size())));
            std::vector<cv::Mat> panels = {
                texture_image(level.warp, level.appearance.mean - 3 * sd * mode, zoom),
                texture_image(level.warp, mode * stretch, zoom),
                texture_image(level.warp, level.appearance.mean + 3 * sd * mode, zoom)};
            char text[64];
            std::snprintf(text, sizeof text, "appearance mode %d", i);
            label(panels[1], text);
            written.push_back(write_png(dir, prefix + "appearance_mode_" + std::to_string(i) + ".png",
                                        side_by_side(panels)));
        }
    }
    return written;
}

std::string describe_model(const AamModel& model)
{
    std::ostringstream out;
    const TrainingSettings& s = model.settings;
    out << "source: " << s.source << "\nscheme: " << s.scheme << "\nsamples: " << s.sample_count
        << "\nvertices: " << model.vertex_count() << " (" << model.source_vertex_count << " Candide-3, "
        << model.added_vertices.size() << " added on its edges)"
        << ", triangles: " << (model.levels.empty() ? 0 : model.levels.front().shape.triangles.size())
        << "\nthresholds: shape " << s.shape_variance << " (max " << s.max_shape_modes
        << " modes), appearance " << s.appearance_variance << " (max " << s.max_appearance_modes
        << " modes)\n";
    char line[256];
    std::snprintf(line, sizeof line,
                  "box-to-shape: scale %.4f per box px, angle %.3f rad, offset (%.3f, %.3f) box widths, from "
                  "%d detections\n",
                  model.box_to_shape.scale_per_box_px, model.box_to_shape.angle_rad,
                  model.box_to_shape.offset_x, model.box_to_shape.offset_y, model.box_to_shape.samples);
    out << line;
    for (std::size_t l = 0; l < model.levels.size(); ++l)
    {
        const AamLevel& level = model.levels[l];
        std::snprintf(
            line, sizeof line,
            "level %zu: frame %dx%d (scale %.3g), %d pixels, %d shape modes retaining %.1f%%, %d appearance "
            "modes retaining %.1f%%, update matrix %ldx%ld\n",
            l, level.warp.width, level.warp.height, level.frame_scale, level.warp.pixel_count(),
            level.shape.mode_count(), 100.0 * level.shape.retained_variance, level.appearance.mode_count(),
            100.0 * level.appearance.retained_variance, static_cast<long>(level.update.rows()),
            static_cast<long>(level.update.cols()));
        out << line;
    }
    return out.str();
}

} // namespace facedrive::aam
