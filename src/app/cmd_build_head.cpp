// facedrive build-head: synthesise one morph target per FAP on a head description with the anatomical
// model (src/anatomy) and write the animatable face model as glTF 2.0 (docs/afm-format.md); with --arkit
// also the 52 ARKit shapes as named morph targets made from those FAP targets (src/interop).
#include "afm/gltf_io.hpp"
#include "anatomy/anatomy_config.hpp"
#include "anatomy/face_model_builder.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "head/head_description.hpp"
#include "interop/arkit_targets.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"
#include "render/procedural_eyes.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace facedrive::app
{
namespace
{
struct BuildHeadArgs
{
    std::string head, out, data, side_view;
    int threads = 0;
    int smooth = anatomy::BuildOptions{}.smoothing_iterations;
    std::vector<int> faps;
    bool quiet = false;
    bool no_decouple = false;
    bool arkit = false;
};

void print_report(const anatomy::BuildReport& report)
{
    std::printf("%-4s %-24s %-16s %9s %9s %7s %5s %s\n", "FAP", "name", "generator", "reference", "reached",
                "offaxis", "iter", "notes");
    for (const auto& t : report.targets)
    {
        std::string notes = t.warning;
        if (!t.converged)
        {
            notes += std::string(notes.empty() ? "" : "; ") + "residual " + std::to_string(t.residual) +
                     " above " + std::to_string(t.residual_limit);
        }
        std::printf("%-4d %-24s %-16s %9.0f %9.1f %7.2f %5d %s\n", t.fap, t.name.c_str(), t.generator.c_str(),
                    t.reference_value, t.achieved_value, t.off_axis, t.iterations, notes.c_str());
    }
    for (const auto& s : report.skipped)
    {
        std::printf("skipped %s\n", s.c_str());
    }
    for (const auto& d : report.decoupling)
    {
        std::string faps;
        for (const int f : d.faps)
        {
            faps += (faps.empty() ? "" : " ") + std::to_string(f);
        }
        std::printf("decoupled FAPs %s (%s direction): cross-talk %.2f -> %.2f\n", faps.c_str(),
                    d.negative ? "negative" : "positive", d.largest_cross, d.largest_after);
    }
    for (const auto& h : report.held_points)
    {
        std::printf(
            "FAP %d (%s direction) holds %zu FAPs' points still: their largest value per unit %.2f -> "
            "%.3f\n",
            h.fap, h.reference_value < 0 ? "negative" : "positive", h.held_faps.size(), h.largest_before,
            h.largest_after);
    }
    if (report.refinement.rounds > 0)
    {
        std::printf("refined the skin near the lips and eyelids: %zu triangles split, %zu vertices added (%d "
                    "rounds)\n",
                    report.refinement.split_triangles, report.refinement.added_vertices,
                    report.refinement.rounds);
    }
    std::printf("tissue: %zu nodes, %zu unknowns, %zu springs; head pivot: %s\n", report.tissue_nodes,
                report.unknowns, report.springs, report.head_pivot_source.c_str());
}

// Side views (from the face's left) of the neutral head and of its open_jaw target, with the estimated
// condyles (the jaw's rotation axis) and the chin's (FDP 2.1) path: to check where the jaw hinges and that
// the chin moves down and back as it opens.
void write_side_view(const std::string& path, const afm::FaceModel& model, const anatomy::BuildReport& report)
{
    constexpr int size = 480;
    render::RenderOptions options;
    options.width = options.height = size;
    options.use_texture = false;
    options.hidden_parts = model.hidden_parts;
    options.strand_parts = model.strand_parts;
    options.strand_opacity = afm::strand_part_opacity;
    render::MeshRenderer renderer(options);
    renderer.set_mesh(model.neutral);
    Eigen::AlignedBox3f box;
    for (const auto& [name, p] : model.fdp_positions)
    {
        box.extend(p);
    }
    box.extend(report.condyle_left.cast<float>());
    const render::Camera camera =
        render::frame_box(box, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), size, size, 0.8f);
    renderer.set_camera(camera);
    const int jaw = model.find_target(3, 1.0);
    const auto chin = model.fdp_positions.find("2.1");
    Eigen::Index chin_vertex = -1;
    if (chin != model.fdp_positions.end())
    {
        (model.neutral.positions.colwise() - chin->second).colwise().squaredNorm().minCoeff(&chin_vertex);
    }
    const auto pixel = [&](const Eigen::Vector3f& p)
    {
        const Eigen::Vector3f q = camera.project(p, size, size);
        return cv::Point(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    };
    std::vector<cv::Mat> cells;
    for (const bool open : {false, true})
    {
        if (open && jaw < 0)
        {
            break;
        }
        const Eigen::Vector3f chin_delta =
            open && chin_vertex >= 0
                ? Eigen::Vector3f(
                      model.targets[static_cast<std::size_t>(jaw)].position_deltas.col(chin_vertex))
                : Eigen::Vector3f::Zero();
        renderer.update_positions(
            open ? Eigen::Matrix3Xf(model.neutral.positions +
                                    model.targets[static_cast<std::size_t>(jaw)].position_deltas)
                 : model.neutral.positions);
        cv::Mat cell = renderer.render();
        for (const auto& c : {report.condyle_left, report.condyle_right})
        {
            cv::circle(cell, pixel(c.cast<float>()), 6, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
        }
        cv::line(cell, pixel(report.condyle_left.cast<float>()), pixel(report.condyle_right.cast<float>()),
                 cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
        std::string text =
            open ? "open_jaw at " + std::to_string(static_cast<int>(
                                        model.targets[static_cast<std::size_t>(jaw)].reference_value))
                 : "neutral: condyles (red)";
        if (chin != model.fdp_positions.end())
        {
            cv::circle(cell, pixel(chin->second), 4, cv::Scalar(0, 255, 255), -1, cv::LINE_AA);
            if (open)
            {
                cv::arrowedLine(cell, pixel(chin->second), pixel(chin->second + chin_delta),
                                cv::Scalar(0, 255, 255), 2, cv::LINE_AA, 0, 0.2);
                const double mns = model.fapu.count("MNS0") != 0 ? model.fapu.at("MNS0") : 1.0;
                char info[96];
                std::snprintf(info, sizeof info, ": chin down %.2f, back %.2f MNS0", -chin_delta.y() / mns,
                              -chin_delta.z() / mns);
                text += info;
            }
        }
        cv::putText(cell, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255),
                    1, cv::LINE_AA);
        cells.push_back(cell);
    }
    cv::Mat sheet;
    cv::hconcat(cells, sheet);
    render::write_image(path, sheet);
}

int run_build_head(const BuildHeadArgs& args)
{
    const auto start = std::chrono::steady_clock::now();
    const auto description = head::load_head_description(args.head);
    const auto mesh = head::load_head_mesh(description);
    const auto config =
        args.data.empty() ? anatomy::load_anatomy_config() : anatomy::load_anatomy_config(args.data);
    anatomy::BuildOptions options;
    options.progress = stderr_progress();
    options.threads = args.threads;
    options.faps = args.faps;
    options.smoothing_iterations = args.smooth;
    options.decouple = !args.no_decouple;
    anatomy::BuildReport report;
    std::optional<interop::ArkitRetarget> retarget; // read first: a bad table fails before the long build
    if (args.arkit)
    {
        retarget = interop::ArkitRetarget::load_default();
    }
    afm::FaceModel model = anatomy::build_face_model(description, mesh, config, options, &report);
    if (render::add_procedural_eyes(model))
    {
        std::cout << "eyes: procedural sclera, iris and pupil texture on the eyeballs (the head has none)\n";
    }
    interop::ArkitTargetsReport arkit;
    if (retarget)
    {
        arkit = interop::add_arkit_targets(model, *retarget);
    }
    afm::write_face_model_glb(args.out, model);
    if (!args.side_view.empty())
    {
        write_side_view(args.side_view, model, report);
    }
    if (!args.quiet)
    {
        print_report(report);
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (args.arkit)
    {
        std::string empty, missing;
        for (const auto& name : arkit.empty_shapes)
        {
            empty += " " + name;
        }
        for (const int fap : arkit.missing_faps)
        {
            missing += " " + std::to_string(fap);
        }
        std::printf("ARKit: %zu shapes as named targets; empty (the head cannot show their FAPs):%s; FAPs "
                    "without a target or rig:%s\n",
                    model.named_targets.size(), empty.empty() ? " none" : empty.c_str(),
                    missing.empty() ? " none" : missing.c_str());
    }
    std::printf("wrote %s: %zu vertices, %zu targets; synthesis %.1f s, total %.1f s\n", args.out.c_str(),
                model.neutral.vertex_count(), model.targets.size() + model.named_targets.size(),
                report.synthesis_seconds, total);
    return 0;
}

const Registration registration{Subcommand{
    "build-head", "Synthesise the FAP morph targets of a head description and write an AFM (glTF 2.0)",
    [](CLI::App& app)
    {
        auto args = std::make_shared<BuildHeadArgs>();
        app.add_option("head", args->head, "head description (JSON)")->required()->check(CLI::ExistingFile);
        app.add_option("--out", args->out, "animatable face model to write (.afm.glb)")->required();
        app.add_option("--threads", args->threads, "solver threads (default: tissue_layers.json)");
        app.add_option("--faps", args->faps, "only these FAP numbers (default: every FAP the head can show)")
            ->delimiter(',');
        app.add_option("--smooth", args->smooth,
                       "Laplacian smoothing steps on each target's displacement (0: off)")
            ->capture_default_str()
            ->check(CLI::Range(0, 200));
        app.add_option("--data", args->data, "anatomy data folder (default: data/anatomy)");
        app.add_option(
            "--side-view", args->side_view,
            "also write a side view (PNG) of the neutral and open-jaw head with the condyles marked");
        app.add_flag("--quiet", args->quiet, "do not print the per-target table");
        app.add_flag(
            "--arkit", args->arkit,
            "also write the 52 ARKit blendshapes as morph targets (made from the FAP targets through "
            "data/interop/arkit_faps.json) for three.js, Blender, game engines");
        app.add_flag(
            "--no-decouple", args->no_decouple,
            "keep overlapping targets as synthesised (each also moves its neighbours' feature points)");
        return std::function<int()>([args] { return run_build_head(*args); });
    },
    340}};
} // namespace
} // namespace facedrive::app
