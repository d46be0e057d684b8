// facedrive demo: the whole pipeline on the shared default assets, as a sequence of cached stages that
// are ordinary facedrive subcommands (so every step is something a user can also run by hand):
// train a person-specific AAM from franck.webm, track the video into points and a FAP stream, plot the
// FAPs, build the animatable ICT head, play the stream on it, write the side-by-side video and an HTML
// page with the results, each stage's timing and the web player's interactive head (when the folder is
// served: `facedrive serve --root OUT`). Independent stages run side by side (demo_phases).
#include "app/self_program.hpp"
#include "app/subcommand.hpp"
#include "core/assets.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "core/stage_runner.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

namespace facedrive::app
{
namespace
{
namespace fs = std::filesystem;

struct DemoOptions
{
    fs::path out_dir = "out/demo";
    int train_frames = 40;
    bool force = false;
};

std::vector<Stage> demo_stages(const DemoOptions& options, const fs::path& exe)
{
    const auto video = asset_path("video/franck.webm");
    const auto head_json = data_path("heads/ict.head.json");
    const auto& d = options.out_dir;
    const std::string facedrive = exe.string();
    auto path = [&](const char* name) { return (d / name).string(); };
    return {
        {"train",
         {facedrive, "train", "--video", video.string(), "--auto", "--frames",
          std::to_string(options.train_frames), "--out", path("franck.aam")},
         {video},
         {d / "franck.aam"}},
        {"track",
         {facedrive, "track", "--model", path("franck.aam"), "--input", video.string(), "--points",
          path("franck.jsonl"), "--fap", path("franck.fap"), "--neutral", "auto", "--overlay",
          path("tracking.mp4")},
         {video, d / "franck.aam"},
         {d / "franck.jsonl", d / "franck.fap", d / "tracking.mp4"}},
        {"fap-plot",
         {facedrive, "fap-plot", path("franck.fap"), "--out", path("fap_plot.png")},
         {d / "franck.fap"},
         {d / "fap_plot.png"}},
        {"build-head",
         {facedrive, "build-head", head_json.string(), "--out", path("ict.afm.glb")},
         // The head description, its mesh and the anatomy data (tissue, muscles, targets) it is built from.
         {head_json, asset_path("heads/ict/generic_neutral_mesh.obj"), data_path("anatomy")},
         {d / "ict.afm.glb"}},
        {"play",
         {facedrive, "play", "--head", path("ict.afm.glb"), "--fap", path("franck.fap"), "--out",
          path("head.mp4"), "--side-by-side", video.string(), "--points", path("franck.jsonl"),
          "--contact-sheet", path("contact_sheet.png"), "--antialias", "edges"},
         {d / "ict.afm.glb", d / "franck.fap", d / "franck.jsonl", video},
         {d / "head.mp4", d / "contact_sheet.png"}},
        {"export-gltf",
         {facedrive, "play", "--head", path("ict.afm.glb"), "--fap", path("franck.fap"), "--gltf",
          path("franck_ict.glb")},
         {d / "ict.afm.glb", d / "franck.fap"},
         {d / "franck_ict.glb"}},
    };
}

// The stages in phases of independent lanes: a lane runs its stages in order, the lanes of a phase run
// at the same time (the head is built while the AAM is trained and the video tracked; the animation is
// exported to glTF while the video is rendered). Every stage of demo_stages appears once.
std::vector<std::vector<std::vector<std::string>>> demo_phases()
{
    return {{{"train", "track", "fap-plot"}, {"build-head"}}, {{"play"}, {"export-gltf"}}};
}

std::string format_seconds(double seconds)
{
    std::ostringstream out;
    out << std::fixed << std::setprecision(seconds < 10 ? 1 : 0) << seconds << " s";
    return out.str();
}

void write_page(const fs::path& out_dir, const std::vector<StageOutcome>& outcomes, double total_seconds)
{
    write_file_atomically(
        out_dir / "index.html",
        [&](std::ostream& html)
        {
            html
                << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>facedrive "
                   "demo</title>\n"
                   "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
                   "video,img{max-width:100%;border:1px solid #ccc}table{border-collapse:collapse}"
                   "td,th{padding:4px 12px;border-bottom:1px solid "
                   "#ddd;text-align:left}</style></head><body>\n"
                   "<h1>facedrive demo</h1>\n<p>The FGNet talking-face video, tracked by a person-specific "
                   "AAM "
                   "trained automatically from the video itself, encoded as MPEG-4 FAPs and played on the "
                   "ICT "
                   "head's physically synthesised morph targets.</p>\n"
                   "<h2>Source and animated head</h2>\n<video src=\"head.mp4\" controls muted loop></video>\n"
                   "<p><img src=\"contact_sheet.png\" alt=\"frames of the animation\"></p>\n"
                   "<h2>Interactive head</h2>\n"
                   "<p>The tracked FAP stream played by the web player (three.js) on the same head, in "
                   "sync with the tracking video: drag to turn the head, play, pause and seek below "
                   "it.</p>\n"
                   "<p id=\"player-note\"></p>\n"
                   "<iframe id=\"player\" title=\"interactive head\" hidden "
                   "style=\"width:100%;height:560px;border:1px solid #ccc\"></iframe>\n"
                   "<script>\n"
                   "if (location.protocol === 'file:') {\n"
                   "  document.getElementById('player-note').innerHTML = 'The interactive head needs the "
                   "page served over HTTP: run <code>./facedrive serve --root "
                << out_dir.string()
                << "</code> and open <a "
                   "href=\"http://127.0.0.1:8080/\">http://127.0.0.1:8080/</a>.';\n"
                   "} else {\n"
                   "  const player = document.getElementById('player');\n"
                   "  player.src = '/web/index.html?head=/ict.afm.glb&fap=/franck.fap&video=/tracking.mp4';\n"
                   "  player.hidden = false;\n"
                   "}\n"
                   "</script>\n"
                   "<h2>Tracking</h2>\n<video src=\"tracking.mp4\" controls muted></video>\n"
                   "<h2>FAP stream</h2>\n<p><a href=\"franck.fap\">franck.fap</a></p><img "
                   "src=\"fap_plot.png\" "
                   "alt=\"FAP "
                   "curves\">\n<h2>Stages</h2>\n<table><tr><th>stage</th><th>time</th><th></th></tr>\n";
            for (const auto& outcome : outcomes)
            {
                html << "<tr><td>" << outcome.name << "</td><td>" << format_seconds(outcome.seconds)
                     << "</td><td>"
                     << (outcome.reused ? "reused (time of the run that made it)" : "computed now")
                     << "</td></tr>\n";
            }
            html << "<tr><th>this run</th><th>" << format_seconds(total_seconds) << "</th><th></th></tr>\n"
                 << "</table>\n<p>Downloads: <a href=\"ict.afm.glb\">animatable ICT head (glTF)</a>, "
                    "<a href=\"franck_ict.glb\">the animation as glTF (Blender, three.js)</a>, <a "
                    "href=\"franck.aam\">AAM</a>, <a href=\"franck.jsonl\">tracked "
                    "points</a>.</p>\n</body></html>\n";
        });
}

int run_demo(const DemoOptions& options)
{
    const auto start = std::chrono::steady_clock::now();
    const auto exe = self_executable();
    fs::create_directories(options.out_dir);
    if (options.force)
    {
        fs::remove_all(options.out_dir / ".stages");
    }
    StageRunner runner(options.out_dir / ".stages", program_identity(exe));
    const std::vector<Stage> stages = demo_stages(options, exe);
    std::vector<StageOutcome> outcomes(stages.size());
    std::mutex log_mutex;
    // Runs one lane's stages in order (each a child process), recording their outcomes by stage index.
    auto run_lane = [&](const std::vector<std::string>& names)
    {
        for (const auto& name : names)
        {
            const auto it =
                std::find_if(stages.begin(), stages.end(), [&](const Stage& s) { return s.name == name; });
            if (it == stages.end())
            {
                throw Error("demo: no stage named " + name);
            }
            const auto index = static_cast<std::size_t>(it - stages.begin());
            {
                std::lock_guard lock(log_mutex);
                std::cerr << "== demo: " << name << "\n";
            }
            outcomes[index] = runner.run(*it);
            std::lock_guard lock(log_mutex);
            std::cerr << "== demo: " << name
                      << (outcomes[index].reused ? " reused"
                                                 : " done in " + format_seconds(outcomes[index].seconds))
                      << "\n";
        }
    };
    for (const auto& phase : demo_phases())
    {
        // The lanes of a phase share no files, so they run side by side; a failed stage fails the demo
        // once every lane has stopped.
        std::vector<std::exception_ptr> failures(phase.size());
        std::vector<std::thread> lanes;
        for (std::size_t lane = 0; lane < phase.size(); ++lane)
        {
            lanes.emplace_back(
                [&, lane]
                {
                    try
                    {
                        run_lane(phase[lane]);
                    }
                    catch (...)
                    {
                        failures[lane] = std::current_exception();
                    }
                });
        }
        for (auto& lane : lanes)
        {
            lane.join();
        }
        for (const auto& failure : failures)
        {
            if (failure)
            {
                std::rethrow_exception(failure);
            }
        }
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_page(options.out_dir, outcomes, total);
    std::cout << "demo finished in " << format_seconds(total) << "; open "
              << (options.out_dir / "index.html").string() << "\n"
              << "watch the head in a browser: ./facedrive serve --root " << options.out_dir.string()
              << " (then open http://127.0.0.1:8080/)\n";
    return 0;
}

const Registration registration{Subcommand{
    "demo", "Run the whole pipeline on the shared default assets and write an HTML page of the results",
    [](CLI::App& cmd)
    {
        auto options = std::make_shared<DemoOptions>();
        cmd.add_option("--out", options->out_dir, "Output folder")->capture_default_str();
        cmd.add_option("--frames", options->train_frames, "Training frames chosen from the video")
            ->capture_default_str();
        cmd.add_flag("--force", options->force, "Recompute every stage even when its inputs are unchanged");
        return std::function<int()>([options] { return run_demo(*options); });
    },
    10}};
} // namespace
} // namespace facedrive::app
