#include "track/fap_plot.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace facedrive::track
{
namespace
{

struct Panel
{
    std::string title;
    std::vector<mpeg4::FapId> faps;
};

// Panel of a FAP: jaw and inner lips, outer lips, eyes, brows, head, the rest, and gaze (the eyeball
// rotations 23-26 share the eye group but are angles, so they get their own scale).
int panel_of(mpeg4::FapId id)
{
    using G = mpeg4::FapGroup;
    if (id.number >= 23 && id.number <= 26)
    {
        return 3;
    }
    switch (mpeg4::fap_info(id).group)
    {
    case G::JawChinInnerLips:
        return 0;
    case G::OuterLips:
        return 1;
    case G::Eyes:
        return 2;
    case G::Eyebrows:
        return 4;
    case G::HeadRotation:
        return 5;
    default:
        return 6;
    }
}

const char* const panel_titles[] = {"jaw, chin and inner lips",     "outer lips", "eyes",
                                    "gaze (eyeball yaw and pitch)", "eyebrows",   "head rotation",
                                    "cheeks, nose, tongue, ears"};

// Distinct colours (BGR) that read on white.
const cv::Scalar palette[] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                              {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
                              {34, 189, 188},  {207, 190, 23}};

std::string format_value(double v)
{
    if (std::abs(v) < 1e-9)
    {
        return "0";
    }
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, std::abs(v) >= 10 || v == std::round(v) ? "%.0f" : "%.1f", v);
    return buffer;
}

double nice_step(double range, int target_ticks)
{
    const double raw = range / std::max(1, target_ticks);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    for (const double m : {1.0, 2.0, 5.0, 10.0})
    {
        if (m * magnitude >= raw)
        {
            return m * magnitude;
        }
    }
    return 10 * magnitude;
}

} // namespace

cv::Mat render_fap_plot(const mpeg4::FapSequence& sequence, const FapPlotOptions& options)
{
    std::vector<mpeg4::FapId> chosen = options.faps;
    if (chosen.empty())
    {
        for (int n = 3; n <= mpeg4::fap_count; ++n)
        {
            const mpeg4::FapId id{n};
            if (std::any_of(sequence.frames.begin(), sequence.frames.end(),
                            [&](const mpeg4::FapFrame& f) { return f.has(id); }))
            {
                chosen.push_back(id);
            }
        }
    }
    for (const auto id : chosen)
    {
        if (id.number < 3 || id.number > mpeg4::fap_count)
        {
            throw Error("fap-plot: FAP " + std::to_string(id.number) + " cannot be plotted (choose 3..68)");
        }
    }
    if (chosen.empty() || sequence.frames.empty())
    {
        throw Error("fap-plot: the sequence '" + sequence.name + "' has no low-level FAP values to plot");
    }
    std::vector<Panel> panels(std::size(panel_titles));
    for (std::size_t p = 0; p < panels.size(); ++p)
    {
        panels[p].title = panel_titles[p];
    }
    for (const auto id : chosen)
    {
        panels[static_cast<std::size_t>(panel_of(id))].faps.push_back(id);
    }
    std::erase_if(panels, [](const Panel& p) { return p.faps.empty(); });

    constexpr int margin_left = 70, legend_width = 260, margin_top = 40, gap = 28, margin_bottom = 40;
    constexpr int line_height = 16;
    const int plot_width = options.width_px - margin_left - legend_width - 20;
    std::vector<int> heights;
    int total_height = margin_top + margin_bottom;
    for (const auto& panel : panels)
    {
        heights.push_back(
            std::max(options.min_panel_height_px, static_cast<int>(panel.faps.size()) * line_height + 30));
        total_height += heights.back() + gap;
    }
    cv::Mat image(total_height, options.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
    const double rate = sequence.frame_rate > 0 ? sequence.frame_rate : 25.0;
    const double t0 = sequence.frames.front().frame_number / rate;
    const double t1 = std::max(t0 + 1.0 / rate, sequence.frames.back().frame_number / rate);
    const auto font = cv::FONT_HERSHEY_SIMPLEX;
    const cv::Scalar ink(40, 40, 40), grid(225, 225, 225);

    char header[256];
    std::snprintf(header, sizeof header,
                  "%s   %zu frames at %.4g fps (%.1f s); values in FAP units (head: 1e-5 rad)",
                  sequence.name.c_str(), sequence.frames.size(), rate, t1 - t0);
    cv::putText(image, header, {margin_left, 24}, font, 0.55, ink, 1, cv::LINE_AA);

    int top = margin_top;
    for (std::size_t p = 0; p < panels.size(); ++p)
    {
        const Panel& panel = panels[p];
        const int h = heights[p];
        // Value range over the panel's FAPs (always including 0).
        double lo = 0, hi = 0;
        for (const auto& frame : sequence.frames)
        {
            for (const auto id : panel.faps)
            {
                if (frame.has(id))
                {
                    lo = std::min(lo, frame.value(id));
                    hi = std::max(hi, frame.value(id));
                }
            }
        }
        if (hi - lo < 1e-9)
        {
            hi = lo + 1;
        }
        const double pad = 0.05 * (hi - lo);
        lo -= pad;
        hi += pad;
        const auto x_of = [&](double t)
        { return margin_left + static_cast<int>((t - t0) / (t1 - t0) * plot_width); };
        const auto y_of = [&](double v) { return top + static_cast<int>((hi - v) / (hi - lo) * h); };

        cv::rectangle(image, {margin_left, top}, {margin_left + plot_width, top + h},
                      cv::Scalar(180, 180, 180), 1);
        const double y_step = nice_step(hi - lo, 4);
        for (double v = std::ceil(lo / y_step) * y_step; v <= hi; v += y_step)
        {
            cv::line(image, {margin_left, y_of(v)}, {margin_left + plot_width, y_of(v)}, grid, 1);
            cv::putText(image, format_value(v), {4, y_of(v) + 4}, font, 0.38, ink, 1, cv::LINE_AA);
        }
        const double t_step = nice_step(t1 - t0, 12);
        for (double t = std::ceil(t0 / t_step) * t_step; t <= t1 + 1e-9; t += t_step)
        {
            cv::line(image, {x_of(t), top}, {x_of(t), top + h}, grid, 1);
            if (p + 1 == panels.size())
            {
                cv::putText(image, format_value(t) + " s", {x_of(t) - 12, top + h + 16}, font, 0.38, ink, 1,
                            cv::LINE_AA);
            }
        }
        cv::line(image, {margin_left, y_of(0)}, {margin_left + plot_width, y_of(0)},
                 cv::Scalar(120, 120, 120), 1);
        cv::putText(image, panel.title, {margin_left + 6, top + 16}, font, 0.5, ink, 1, cv::LINE_AA);

        for (std::size_t k = 0; k < panel.faps.size(); ++k)
        {
            const auto id = panel.faps[k];
            const cv::Scalar colour = palette[k % std::size(palette)];
            const int thickness = k < std::size(palette) ? 2 : 1; // second round of colours: thinner
            std::vector<cv::Point> run;
            const auto flush = [&]
            {
                if (run.size() == 1)
                {
                    cv::circle(image, run.front(), 1, colour, -1);
                }
                else if (run.size() > 1)
                {
                    cv::polylines(image, run, false, colour, thickness, cv::LINE_AA);
                }
                run.clear();
            };
            for (const auto& frame : sequence.frames)
            {
                if (!frame.has(id))
                {
                    flush();
                    continue;
                }
                run.emplace_back(x_of(frame.frame_number / rate), y_of(frame.value(id)));
            }
            flush();
            const int ly = top + 12 + static_cast<int>(k) * line_height;
            const int lx = margin_left + plot_width + 14;
            cv::line(image, {lx, ly - 4}, {lx + 22, ly - 4}, colour, thickness, cv::LINE_AA);
            const auto& info = mpeg4::fap_info(id);
            cv::putText(image, std::to_string(id.number) + " " + std::string(info.name), {lx + 28, ly}, font,
                        0.4, ink, 1, cv::LINE_AA);
        }
        top += h + gap;
    }
    return image;
}

void write_fap_plot(const std::filesystem::path& path, const mpeg4::FapSequence& sequence,
                    const FapPlotOptions& options)
{
    const cv::Mat image = render_fap_plot(sequence, options);
    AtomicOutput output(path);
    if (!cv::imwrite(output.temp_path().string(), image))
    {
        throw Error(path.string() + ": cannot write the plot image");
    }
    output.commit();
}

} // namespace facedrive::track
