#include "track/aam_fitter.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <string>

namespace facedrive::track
{

void AamFitterOptions::set_algorithm(std::string_view name)
{
    aam::FitAlgorithm algorithm = aam::FitAlgorithm::ProjectOut;
    float huber = 0;
    if (name == "sic")
    {
        algorithm = aam::FitAlgorithm::Simultaneous;
    }
    else if (name == "sic-huber")
    {
        algorithm = aam::FitAlgorithm::Simultaneous;
        huber = 1.345f; // Huber's constant for 95% efficiency under Gaussian noise
    }
    else if (name != "poic")
    {
        throw Error("unknown fitter '" + std::string(name) + "' (expected poic, sic or sic-huber)");
    }
    for (aam::FitOptions* o : {&from_shape, &from_box})
    {
        o->algorithm = algorithm;
        o->huber = huber;
    }
}

void AamShapeFitter::fit_from_box(const cv::Mat& gray_f32, const cv::Rect& box, FitOutcome& out)
{
    // Offsets in box widths (dx, dy) and scale factors; the first is the box itself.
    static constexpr std::array<std::array<float, 3>, 9> starts{{{0, 0, 1},
                                                                 {-0.06f, 0, 1},
                                                                 {0.06f, 0, 1},
                                                                 {0, -0.06f, 1},
                                                                 {0, 0.06f, 1},
                                                                 {0, 0, 0.93f},
                                                                 {0, 0, 1.07f},
                                                                 {-0.04f, -0.04f, 1},
                                                                 {0.04f, 0.04f, 1}}};
    const int count = std::clamp(options_.detection_starts, 1, static_cast<int>(starts.size()));
    aam::FitResult& best = result_;
    best.status = aam::FitStatus::Diverged;
    best.quality.score = -1;
    for (int i = 0; i < count; ++i)
    {
        const auto& [dx, dy, scale] = starts[static_cast<std::size_t>(i)];
        aam::FitParams start = fitter_.start_from_box(box);
        const float w = static_cast<float>(box.width);
        start.pose = aam::Similarity::from_scale_angle(start.pose.scale() * scale, start.pose.angle_rad(),
                                                       start.pose.tx + dx * w, start.pose.ty + dy * w);
        aam::FitResult& r = attempt_;
        fitter_.fit(gray_f32, start, options_.from_box, r);
        const bool usable = r.status != aam::FitStatus::Diverged;
        const bool best_usable = best.status != aam::FitStatus::Diverged;
        if (best.quality.score < 0 || (usable && !best_usable) ||
            (usable == best_usable && r.quality.score > best.quality.score))
        {
            std::swap(best, r);
        }
    }
    outcome(best, out);
}

} // namespace facedrive::track
