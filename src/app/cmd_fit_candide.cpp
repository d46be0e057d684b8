// facedrive fit-candide: fits Candide-3 (pose, shape and animation units) to the landmarks of one image and
// writes an overlay picture and/or a JSON report.
#include "app/subcommand.hpp"
#include "candide/fdp_map.hpp"
#include "candide/fit.hpp"
#include "candide/fit_output.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace facedrive::app
{
namespace
{
struct FitCandideArgs
{
    std::string image, landmarks, scheme = "ibug68", overlay, json;
    bool ids = false;
};

int fit_candide(const FitCandideArgs& args)
{
    const auto model = candide::load_default_model();
    const auto scheme = candide::load_scheme(args.scheme);
    const auto landmarks = facedrive::read_pts(args.landmarks);
    const auto result = candide::fit_to_landmarks(model, scheme, landmarks);
    std::printf(
        "rms_px %.3f  landmarks %d  iterations %d  scale_px %.1f  pitch %.1f deg  yaw %.1f deg  roll %.1f "
        "deg\n",
        result.rms_px, result.landmarks_used, result.iterations, result.pose.scale_px,
        result.pose.rotation_rad.x() * 57.29578, result.pose.rotation_rad.y() * 57.29578,
        result.pose.rotation_rad.z() * 57.29578);
    if (!args.overlay.empty())
    {
        candide::OverlayOptions options;
        options.draw_landmark_ids = args.ids;
        options.draw_vertex_ids = args.ids;
        candide::write_fit_overlay(args.overlay, args.image, model, scheme, landmarks, result, options);
    }
    if (!args.json.empty())
    {
        candide::write_fit_json(args.json, model, candide::load_default_fdp_map(), scheme, result);
    }
    return 0;
}

const Registration registration{Subcommand{
    "fit-candide", "Fit the Candide-3 face model to an image's landmarks (.pts); write overlay and JSON",
    [](CLI::App& app)
    {
        auto args = std::make_shared<FitCandideArgs>();
        app.add_option("--image", args->image, "Image the landmarks belong to (for the overlay)")->required();
        app.add_option("--landmarks", args->landmarks, "Landmark file (.pts)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--scheme", args->scheme, "Landmark scheme of the .pts file")
            ->check(CLI::IsMember({"ibug68", "cootes58"}));
        app.add_option("--overlay", args->overlay, "Write the image with the fitted wireframe and landmarks");
        app.add_option("--json", args->json, "Write parameters, vertices, feature points and residual");
        app.add_flag("--ids", args->ids, "Label landmarks and vertices in the overlay");
        return std::function<int()>([args] { return fit_candide(*args); });
    },
    210}};
} // namespace
} // namespace facedrive::app
