// facedrive inspect-head: pictures of an animatable face model for a person to look at: a contact sheet of
// the front view of every morph target at full weight (its reference FAP value) after the neutral face, and
// a displacement heat map per target (colour = displacement magnitude relative to the target's largest,
// drawn on the shaded neutral face; occlusion from the renderer's triangle-id buffer).
#include "afm/gltf_io.hpp"
#include "app/contact_sheet.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "render/heat_overlay.hpp"
#include "render/mesh_renderer.hpp"
#include "render/player.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>

namespace facedrive::app
{
namespace
{
struct InspectHeadArgs
{
    std::string model, out;
    int cell = 256, columns = 8;
};

int run_inspect_head(const InspectHeadArgs& args)
{
    if (args.cell < 64 || args.columns < 1)
    {
        throw Error("--cell must be at least 64 pixels and --columns at least 1");
    }
    const afm::FaceModel model = afm::read_face_model_glb(args.model);
    const std::filesystem::path dir(args.out);
    std::filesystem::create_directories(dir / "heat");
    std::filesystem::create_directories(dir / "targets");
    render::RenderOptions options;
    options.width = options.height = args.cell;
    options.hidden_parts = model.hidden_parts;
    render::MeshRenderer textured(options);
    options.use_texture = false;
    options.supersample = 1;
    render::MeshRenderer grey(options);
    const render::Camera camera = render::player_camera(model, args.cell, args.cell);
    for (auto* r : {&textured, &grey})
    {
        r->set_mesh(model.neutral);
        r->set_camera(camera);
    }
    const auto progress = stderr_progress();
    const double es0 = model.fapu.count("ES0") != 0 ? model.fapu.at("ES0") : 1.0;
    std::vector<cv::Mat> cells, heats;
    cells.push_back(textured.render());
    label(cells.back(), "neutral", 0);
    const render::RenderBuffers shaded = grey.render_buffers();
    Eigen::Matrix3Xf positions;
    for (std::size_t k = 0; k < model.targets.size(); ++k)
    {
        const auto& t = model.targets[k];
        positions = model.neutral.positions + t.position_deltas;
        const Eigen::Matrix3Xf normals = t.normal_deltas.cols() == positions.cols()
                                             ? Eigen::Matrix3Xf(model.neutral.normals + t.normal_deltas)
                                             : Eigen::Matrix3Xf();
        textured.update_positions(positions, normals.cols() > 0 ? &normals : nullptr);
        cells.push_back(textured.render());
        const std::string name = std::to_string(t.fap) + " " + t.name;
        label(cells.back(), name, 0);
        label(cells.back(), "@" + std::to_string(static_cast<int>(t.reference_value)), 1);
        const Eigen::VectorXf magnitude = t.position_deltas.colwise().norm().transpose();
        const float max_delta = magnitude.size() > 0 ? magnitude.maxCoeff() : 0.0f;
        heats.push_back(render::heat_overlay(shaded, model.neutral, magnitude, max_delta));
        char text[64];
        std::snprintf(text, sizeof text, "max %.3f ES0", max_delta / es0);
        label(heats.back(), name, 0);
        label(heats.back(), text, 1);
        char file[96];
        std::snprintf(file, sizeof file, "%02d_%s.png", t.fap, t.name.c_str());
        render::write_image(dir / "heat" / file, heats.back());
        render::write_image(dir / "targets" / file, cells.back());
        progress("inspect", k + 1, model.targets.size());
    }
    render::write_image(dir / "contact_sheet.png", tile(cells, args.columns));
    if (!heats.empty())
    {
        render::write_image(dir / "heat_sheet.png", tile(heats, args.columns));
    }
    std::cout << "wrote " << (dir / "contact_sheet.png").string() << ", " << (dir / "heat_sheet.png").string()
              << " and " << heats.size() << " heat maps in " << (dir / "heat").string() << "\n";
    return 0;
}

const Registration registration{
    Subcommand{"inspect-head", "Contact sheet and displacement heat maps of every morph target of an AFM",
               [](CLI::App& app)
               {
                   auto args = std::make_shared<InspectHeadArgs>();
                   app.add_option("model", args->model, "animatable face model (.afm.glb)")
                       ->required()
                       ->check(CLI::ExistingFile);
                   app.add_option("--out", args->out,
                                  "folder for contact_sheet.png, heat_sheet.png, heat/*.png, targets/*.png")
                       ->required();
                   app.add_option("--cell", args->cell, "size of one picture in pixels (default 256)");
                   app.add_option("--columns", args->columns, "pictures per row (default 8)");
                   return std::function<int()>([args] { return run_inspect_head(*args); });
               },
               345}};
} // namespace
} // namespace facedrive::app
