// facedrive render-head: a picture of a head description, optionally with its feature points.
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "head/head_description.hpp"
#include "render/head_view.hpp"
#include "render/mesh_renderer.hpp"

#include <cmath>
#include <iostream>

namespace facedrive::app
{
namespace
{
struct RenderHeadArgs
{
    std::string head, out, size = "800x800";
    bool show_fdp = false, no_labels = false;
    double yaw_deg = 0;
};

int run_render_head(const RenderHeadArgs& args)
{
    render::HeadViewOptions options;
    if (std::sscanf(args.size.c_str(), "%dx%d", &options.width, &options.height) != 2 || options.width <= 0 ||
        options.height <= 0)
    {
        throw Error("--size: expected WIDTHxHEIGHT, e.g. 800x600, got '" + args.size + "'");
    }
    options.show_fdp = args.show_fdp;
    options.labels = !args.no_labels;
    options.yaw_rad = static_cast<float>(args.yaw_deg * M_PI / 180.0);
    const auto description = head::load_head_description(args.head);
    const auto mesh = head::load_head_mesh(description);
    render::write_image(args.out, render::render_head_view(description, mesh, options));
    std::cout << "wrote " << args.out << "\n";
    return 0;
}

const Registration registration{Subcommand{
    "render-head", "Render a head description to an image, optionally with its feature points",
    [](CLI::App& app)
    {
        auto args = std::make_shared<RenderHeadArgs>();
        app.add_option("head", args->head, "head description (JSON)")->required()->check(CLI::ExistingFile);
        app.add_option("--out", args->out, "image to write (PNG)")->required();
        app.add_flag("--show-fdp", args->show_fdp, "draw the feature points and their labels");
        app.add_flag("--no-labels", args->no_labels, "with --show-fdp: points only");
        app.add_option("--size", args->size, "image size WIDTHxHEIGHT (default 800x800)");
        app.add_option("--yaw", args->yaw_deg, "turn the head by this many degrees about the vertical axis");
        return std::function<int()>([args] { return run_render_head(*args); });
    },
    330}};
} // namespace
} // namespace facedrive::app
