// facedrive roundtrip: the closed loop (issue 17). Each FAP stream is played on a head, the video tracked
// by an AAM trained automatically on that video, and the FAPs encoded again; the stages are ordinary
// facedrive subcommands run as cached child processes (build-head, play, train, track), and the per-FAP
// comparison of played and tracked streams, with the readbacks that say where a FAP is lost, is
// pipeline::analyse_roundtrip (roundtrip.hpp).
#include "afm/gltf_io.hpp"
#include "app/self_program.hpp"
#include "app/subcommand.hpp"
#include "core/assets.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "core/stage_runner.hpp"
#include "mpeg4/fap_file.hpp"
#include "pipeline/roundtrip.hpp"

#include <filesystem>
#include <iostream>

namespace facedrive::app
{
namespace
{
namespace fs = std::filesystem;

struct RoundtripArgs
{
    std::string head;
    std::vector<std::string> streams;
    std::string out = "out/roundtrip";
    int train_frames = 40;
    // Forwarded to train. Not train --auto's 0.98: a played stream varies in little but the mouth and the
    // pose; at 0.95 3-4 modes carry the jaw but the lips at a tenth of their motion (docs/afm-format.md).
    std::string shape_variance = "0.99";
    int max_lag = 5;
    double moving_std = 20;
    bool force = false;
};

bool is_face_model(const fs::path& path)
{
    const auto name = path.filename().string();
    return name.size() > 8 && name.compare(name.size() - 8, 8, ".afm.glb") == 0;
}

int run_roundtrip(const RoundtripArgs& args)
{
    const fs::path out = args.out;
    fs::create_directories(out);
    if (args.force)
    {
        fs::remove_all(out / ".stages");
    }
    const auto exe = self_executable();
    const std::string facedrive = exe.string();
    StageRunner runner(out / ".stages", program_identity(exe));
    fs::path model_path = args.head;
    if (!is_face_model(model_path))
    {
        model_path = out / "head.afm.glb";
        std::cerr << "== roundtrip: build-head\n";
        runner.run({"build-head",
                    {facedrive, "build-head", args.head, "--out", model_path.string()},
                    // The head description and the anatomy data (tissue, muscles, targets) it is built from;
                    // the mesh it names is not followed.
                    {args.head, data_path("anatomy")},
                    {model_path}});
    }
    const auto model = afm::read_face_model_glb(model_path);
    std::vector<pipeline::RoundtripResult> results;
    pipeline::RoundtripOptions options;
    options.comparison.max_lag = args.max_lag;
    options.moving_std = args.moving_std;
    for (const auto& stream : args.streams)
    {
        const auto name = fs::path(stream).stem().string();
        const auto video = out / (name + ".mp4"), aam = out / (name + ".aam"),
                   tracked = out / (name + ".tracked.fap");
        std::cerr << "== roundtrip: " << name << ": play, train, track\n";
        runner.run(
            {name + "-play",
             {facedrive, "play", "--head", model_path.string(), "--fap", stream, "--out", video.string()},
             {model_path, stream},
             {video}});
        std::vector<std::string> train{facedrive,
                                       "train",
                                       "--video",
                                       video.string(),
                                       "--auto",
                                       "--frames",
                                       std::to_string(args.train_frames),
                                       "--out",
                                       aam.string()};
        if (!args.shape_variance.empty())
        {
            train.insert(train.end(), {"--shape-variance", args.shape_variance});
        }
        runner.run({name + "-train", train, {video}, {aam}});
        runner.run(
            {name + "-track",
             {facedrive, "track", "--model", aam.string(), "--input", video.string(), "--fap",
              tracked.string(), "--neutral", "auto", "--overlay", (out / (name + ".tracking.mp4")).string()},
             {aam, video},
             {tracked}});
        auto played = mpeg4::read_fap_file(stream).sequence;
        played.name = name;
        results.push_back(
            pipeline::analyse_roundtrip(model, played, mpeg4::read_fap_file(tracked).sequence, options));
        results.back().head = model_path.filename().string();
    }
    const auto table = pipeline::roundtrip_table(results);
    write_file_atomically(out / "roundtrip.md", [&](std::ostream& o) { o << table; });
    pipeline::write_roundtrip_csv(out / "roundtrip.csv", results);
    std::cout << table << "wrote " << (out / "roundtrip.md").string() << " and "
              << (out / "roundtrip.csv").string() << "\n";
    return 0;
}

const Registration registration{Subcommand{
    "roundtrip",
    "Closed loop: play FAP streams on a head, track the render with an AAM trained on it, compare per FAP",
    [](CLI::App& app)
    {
        auto args = std::make_shared<RoundtripArgs>();
        app.add_option("head", args->head,
                       "head description (.head.json, built with build-head) or a .afm.glb")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--fap", args->streams, "FAP stream(s) to play (.fap); repeat for several")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--out", args->out,
                       "folder for the videos, models, tracked streams, roundtrip.md/.csv")
            ->capture_default_str();
        app.add_option("--frames", args->train_frames, "training frames chosen from each video")
            ->capture_default_str();
        app.add_option(
               "--shape-variance", args->shape_variance,
               "train's --shape-variance for the automatic AAM (train --auto's own default is 0.98; 0.95 "
               "keeps 3-4 shape modes on a played stream, which carry the jaw but the lips at a tenth of "
               "their motion: docs/afm-format.md)")
            ->capture_default_str();
        app.add_option("--max-lag", args->max_lag, "lags tried, in frames either way")->capture_default_str();
        app.add_option("--moving-std", args->moving_std,
                       "FAP units: a FAP moves when its played std reaches this")
            ->capture_default_str();
        app.add_flag("--force", args->force, "recompute every stage even when its inputs are unchanged");
        return std::function<int()>([args] { return run_roundtrip(*args); });
    },
    347}};
} // namespace
} // namespace facedrive::app
