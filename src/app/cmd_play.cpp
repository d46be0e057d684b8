// facedrive play: an MPEG-4 FAP stream on an animatable face model, rendered to MP4 / PNG frames (optionally
// beside the tracked source video) or baked into an animated glTF.
#include "afm/gltf_io.hpp"
#include "afm/pose_dump.hpp"
#include "app/missing_faps.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "candide/model.hpp"
#include "core/error.hpp"
#include "mpeg4/fap_file.hpp"
#include "mpeg4/fap_table.hpp"
#include "render/player.hpp"
#include "render/procedural_eyes.hpp"
#include "render/tracked_video.hpp"

#include <iostream>
#include <memory>

namespace facedrive::app
{
namespace
{
struct PlayArgs
{
    std::string head, fap, out, gltf, dump_weights, size = "640x640", side_by_side, points, contact_sheet;
    std::string antialias = "supersample";
};

void print_report(const render::PlayReport& report)
{
    std::cout << report.frames << " frames at " << report.frame_rate << " fps";
    if (report.blend_seconds > 0)
    {
        std::cout << "; blend " << static_cast<long>(report.frames / report.blend_seconds) << " frames/s";
    }
    if (report.render_seconds > 0)
    {
        std::cout << ", render " << static_cast<long>(report.frames / report.render_seconds) << " frames/s";
    }
    std::cout << "\n";
    warn_missing_faps(report.missing_faps);
}

int run_play(const PlayArgs& args)
{
    if (int(!args.out.empty()) + int(!args.gltf.empty()) + int(!args.dump_weights.empty()) != 1)
    {
        throw Error("give exactly one of --out OUT.mp4|DIR, --gltf OUT.glb and --dump-weights OUT.jsonl");
    }
    if (args.side_by_side.empty() != args.points.empty())
    {
        throw Error("--side-by-side VIDEO and --points TRACK.jsonl go together");
    }
    afm::FaceModel model = afm::read_face_model_glb(args.head);
    render::add_procedural_eyes(model); // a model built before eyes had a texture, or without texture
    const auto fap = mpeg4::read_fap_file(args.fap);
    for (const auto& warning : fap.warnings)
    {
        std::cerr << "facedrive: warning: " << warning << "\n";
    }
    if (!args.dump_weights.empty())
    {
        afm::write_poses_jsonl(args.dump_weights, model, fap.sequence);
        std::cout << "wrote " << args.dump_weights << " (" << fap.sequence.frames.size() << " frames, "
                  << model.targets.size() << " weights each)\n";
        return 0;
    }
    if (!args.gltf.empty())
    {
        const auto report = render::export_fap_animation(model, fap.sequence, args.gltf);
        print_report(report);
        std::cout << "wrote " << args.gltf << "\n";
        return 0;
    }
    render::PlayOptions options;
    if (std::sscanf(args.size.c_str(), "%dx%d", &options.width, &options.height) != 2 || options.width <= 0 ||
        options.height <= 0)
    {
        throw Error("--size: expected WIDTHxHEIGHT, e.g. 640x640, got '" + args.size + "'");
    }
    options.supersample = args.antialias == "supersample" ? 2 : 1;
    options.smooth_edges = args.antialias == "edges";
    options.progress = stderr_progress();
    options.contact_sheet = args.contact_sheet;
    std::shared_ptr<render::TrackedVideoPanel> panel;
    if (!args.side_by_side.empty())
    {
        panel = std::make_shared<render::TrackedVideoPanel>(args.side_by_side, args.points,
                                                            candide::load_default_model().triangles);
        options.left_panel = [panel](std::size_t, double time_s) { return panel->frame_at(time_s); };
    }
    const auto report = render::play_fap_sequence(model, fap.sequence, args.out, options);
    print_report(report);
    std::cout << "wrote " << args.out << (report.codec.empty() ? "" : " (" + report.codec + ")") << "\n";
    return 0;
}

const Registration registration{Subcommand{
    "play", "Play a FAP stream on an animatable face model (.afm.glb): video, PNG frames or animated glTF",
    [](CLI::App& app)
    {
        auto args = std::make_shared<PlayArgs>();
        app.add_option("--head", args->head, "animatable face model (.afm.glb, from build-head)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--fap", args->fap, "MPEG-4 FAP stream (ASCII .fap)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--out", args->out, "video (.mp4) or directory of PNG frames to render");
        app.add_option("--gltf", args->gltf, "instead: write the head with the animation as glTF (.glb)");
        app.add_option("--dump-weights", args->dump_weights,
                       "instead: write each frame's morph weights and rotations as JSON lines (to compare "
                       "players, e.g. the web player)");
        app.add_option("--size", args->size, "head panel size WIDTHxHEIGHT (default 640x640)");
        app.add_option("--antialias", args->antialias,
                       "supersample (render at twice the size and average down), edges (one sample per "
                       "pixel, staircase edges smoothed afterwards: faster) or off")
            ->check(CLI::IsMember({"supersample", "edges", "off"}))
            ->capture_default_str();
        app.add_option("--side-by-side", args->side_by_side, "source video shown left of the head")
            ->check(CLI::ExistingFile);
        app.add_option("--points", args->points,
                       "tracked points (JSONL from `facedrive track`) for the wireframe")
            ->check(CLI::ExistingFile);
        app.add_option("--contact-sheet", args->contact_sheet,
                       "also write 12 evenly spaced frames as one PNG");
        return std::function<int()>([args] { return run_play(*args); });
    },
    500}};
} // namespace
} // namespace facedrive::app
