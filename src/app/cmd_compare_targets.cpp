// facedrive compare-targets: how the synthesised morph targets of a head compare with scanned blendshapes
// of the same mesh (anatomy/target_realism.hpp): per scan the fitted FAP values, cosine similarity, peak
// and extent ratios (stdout and realism.json), and a contact sheet per scan of the synthesised field | the
// scan | their difference, each drawn as displacement magnitude on the moved face (same view, one colour
// scale per scan: the scan's largest displacement).
#include "afm/gltf_io.hpp"
#include "anatomy/anatomy_input.hpp"
#include "anatomy/target_realism.hpp"
#include "app/contact_sheet.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "core/assets.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "head/head_description.hpp"
#include "head/mesh_io.hpp"
#include "render/heat_overlay.hpp"
#include "render/mesh_renderer.hpp"
#include "render/player.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

namespace facedrive::app
{
namespace
{
struct CompareTargetsArgs
{
    std::string model, head, scans, map, out;
    int cell = 220;
};

std::string fap_values_text(const anatomy::RealismScore& s)
{
    std::string text;
    for (const auto& [fap, value] : s.fap_values)
    {
        char item[32];
        std::snprintf(item, sizeof item, "%s%d:%+.0f", text.empty() ? "" : " ", fap, value);
        text += item;
    }
    for (const int fap : s.missing_faps)
    {
        text += " " + std::to_string(fap) + ":none";
    }
    return text;
}

int run_compare_targets(const CompareTargetsArgs& args)
{
    if (args.cell < 64)
    {
        throw Error("--cell must be at least 64 pixels");
    }
    const std::filesystem::path map_path =
        args.map.empty() ? anatomy::default_scan_correspondences_path() : std::filesystem::path(args.map);
    const anatomy::ScanCorrespondences map = anatomy::load_scan_correspondences(map_path);
    const std::filesystem::path head_path =
        !args.head.empty() ? std::filesystem::path(args.head) : data_root() / map.head;
    const std::filesystem::path scans_dir =
        args.scans.empty() ? asset_path("heads/ict/expressions") : std::filesystem::path(args.scans);
    const afm::FaceModel model = afm::read_face_model_glb(args.model);
    const auto description = head::load_head_description(head_path);
    const head::Mesh mesh = head::load_head_mesh(description);
    if (mesh.vertex_count() != model.neutral.vertex_count())
    {
        throw Error(args.model + ": " + std::to_string(model.neutral.vertex_count()) + " vertices, but " +
                    head_path.string() + " has " + std::to_string(mesh.vertex_count()) +
                    " (compare a model built from that head)");
    }
    const std::vector<std::uint32_t> skin = anatomy::anatomy_input(description, mesh).skin;
    const Eigen::Matrix3f rotation = description.frame.rotation.cast<float>();

    render::RenderOptions options;
    options.width = options.height = args.cell;
    options.use_texture = false;
    options.hidden_parts = model.hidden_parts;
    render::MeshRenderer renderer(options);
    renderer.set_mesh(model.neutral);
    renderer.set_camera(render::player_camera(model, args.cell, args.cell));
    const render::RenderBuffers neutral_view = renderer.render_buffers();

    const std::filesystem::path out(args.out);
    if (!out.empty())
    {
        std::filesystem::create_directories(out / "scans");
    }
    std::printf("%-18s %7s %6s %6s  %s\n", "scan", "cosine", "peak", "extent", "fitted FAP values");
    nlohmann::json report = nlohmann::json::array();
    std::vector<cv::Mat> cells;
    double sum = 0, lowest = 1;
    const auto progress = stderr_progress();
    head::MeshLoadOptions load;
    load.compute_missing_normals = false;
    for (std::size_t k = 0; k < map.scans.size(); ++k)
    {
        const auto& c = map.scans[k];
        const head::Mesh scan = head::load_obj(scans_dir / (c.scan + ".obj"), load);
        if (scan.vertex_count() != mesh.vertex_count())
        {
            throw Error((scans_dir / (c.scan + ".obj")).string() + ": " +
                        std::to_string(scan.vertex_count()) + " vertices, the head has " +
                        std::to_string(mesh.vertex_count()));
        }
        const Eigen::Matrix3Xf scan_deltas = rotation * (scan.positions - mesh.positions);
        const anatomy::RealismScore s = anatomy::score_against_scan(model, c, scan_deltas, skin);
        sum += s.cosine;
        lowest = std::min(lowest, s.cosine);
        std::printf("%-18s %7.3f %6.2f %6.2f  %s\n", c.scan.c_str(), s.cosine, s.peak_ratio, s.extent_ratio,
                    fap_values_text(s).c_str());
        nlohmann::json fitted = nlohmann::json::object();
        for (const auto& [fap, value] : s.fap_values)
        {
            fitted[std::to_string(fap)] = value;
        }
        report.push_back({{"scan", c.scan},
                          {"cosine", s.cosine},
                          {"peak_ratio", s.peak_ratio},
                          {"extent_ratio", s.extent_ratio},
                          {"scan_peak", s.scan_peak},
                          {"fap_values", fitted},
                          {"missing_faps", s.missing_faps}});
        if (!out.empty())
        {
            const auto scale = static_cast<float>(s.scan_peak);
            const auto view =
                [&](const Eigen::Matrix3Xf& field, const std::string& title, const std::string& info)
            {
                renderer.update_positions(model.neutral.positions + field);
                const Eigen::VectorXf magnitude = field.colwise().norm().transpose();
                cv::Mat cell =
                    render::heat_overlay(renderer.render_buffers(), model.neutral, magnitude, scale);
                label(cell, title, 0);
                label(cell, info, 1);
                return cell;
            };
            char text[96];
            std::snprintf(text, sizeof text, "cos %.2f peak %.2f", s.cosine, s.peak_ratio);
            cells.push_back(view(s.fitted, c.scan + " synth", text));
            label(cells.back(), fap_values_text(s), 2);
            std::snprintf(text, sizeof text, "scale: max %.2f mm",
                          s.scan_peak * description.frame.metres_per_unit * 1000);
            cells.push_back(view(scan_deltas, c.scan + " scan", text));
            const Eigen::VectorXf error = (s.fitted - scan_deltas).colwise().norm().transpose();
            cells.push_back(render::heat_overlay(neutral_view, model.neutral, error, scale));
            label(cells.back(), c.scan + " |synth-scan|", 0);
            cv::Mat row;
            cv::hconcat(std::vector<cv::Mat>(cells.end() - 3, cells.end()), row);
            render::write_image(out / "scans" / (c.scan + ".png"), row);
        }
        progress("compare", k + 1, map.scans.size());
    }
    const double mean = map.scans.empty() ? 0.0 : sum / static_cast<double>(map.scans.size());
    std::printf("mean cosine %.3f, lowest %.3f over %zu scans\n", mean, lowest, map.scans.size());
    if (!out.empty())
    {
        render::write_image(out / "contact_sheet.png", tile(cells, 6));
        const nlohmann::json root{
            {"model", args.model}, {"mean_cosine", mean}, {"lowest_cosine", lowest}, {"scans", report}};
        write_file_atomically(out / "realism.json", [&](std::ostream& o) { o << root.dump(2) << "\n"; });
        std::cout << "wrote " << (out / "contact_sheet.png").string() << ", "
                  << (out / "realism.json").string() << " and " << map.scans.size() << " pictures in "
                  << (out / "scans").string() << "\n";
    }
    return 0;
}

const Registration registration{Subcommand{
    "compare-targets",
    "Score a head's synthesised morph targets against scanned blendshapes of the same mesh (realism)",
    [](CLI::App& app)
    {
        auto args = std::make_shared<CompareTargetsArgs>();
        app.add_option("model", args->model, "animatable face model built from the head (.afm.glb)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--head", args->head,
                       "head description the model was built from (default: the map's)");
        app.add_option("--scans", args->scans,
                       "folder of scanned blendshapes NAME.obj (default: assets heads/ict/expressions)");
        app.add_option("--map", args->map, "scan -> FAP terms (default: data/anatomy/scan_targets.json)");
        app.add_option("--out", args->out, "folder for contact_sheet.png, realism.json, scans/*.png");
        app.add_option("--cell", args->cell, "size of one picture in pixels (default 220)");
        return std::function<int()>([args] { return run_compare_targets(*args); });
    },
    346}};
} // namespace
} // namespace facedrive::app
