// Speed of the whole live chain (issue 10: >= 25 frames/s at 360x288 with rendering): franck.webm
// decoded, tracked, encoded, blended on a head, rendered, composed side by side and written as MP4, once
// pipelined on two threads and once on one; counters give frames/s and each part's ms per frame.
//   bench_live [MODEL.aam] [HEAD.afm.glb] [benchmark flags]
// Without MODEL a small model is trained from the clip first and cached in /tmp; without HEAD a synthetic
// sphere head of about 3000 vertices is used.
// The loop lives in the CLI's sources (app/live_loop.cpp joins track with afm/render and is not part of
// libfacedrive), so it is compiled into this benchmark directly.
#include "aam/model_file.hpp"
#include "afm/gltf_io.hpp"
#include "afm/synthetic.hpp"
#include "app/live_loop.cpp" // NOLINT(bugprone-suspicious-include): see above
#include "core/assets.hpp"
#include "pipeline/training_pipeline.hpp"

#include <benchmark/benchmark.h>
#include <cstring>
#include <filesystem>
#include <string>

namespace
{
using namespace facedrive;
namespace fs = std::filesystem;

fs::path model_path, head_path;

void prepare(int argc, char** argv)
{
    for (int i = 1; i < argc; ++i)
    {
        if (std::strncmp(argv[i], "--", 2) == 0)
        {
            continue;
        }
        (model_path.empty() ? model_path : head_path) = argv[i];
    }
    if (model_path.empty())
    {
        model_path = fs::temp_directory_path() / "facedrive_bench_live.aam";
        if (!fs::exists(model_path))
        {
            pipeline::PipelineOptions training;
            training.frames = 20;
            training.candidates = 60;
            aam::save_model(pipeline::train_from_video_auto(asset_path("video/franck.webm"), training),
                            model_path);
        }
    }
    if (head_path.empty())
    {
        head_path = fs::temp_directory_path() / "facedrive_bench_live.afm.glb";
        afm::SyntheticModelOptions sphere;
        sphere.rings = 50;
        sphere.segments = 60;
        afm::write_face_model_glb(head_path, afm::make_synthetic_face_model(sphere));
    }
}

void BM_LiveChain(benchmark::State& state)
{
    app::LiveOptions options;
    options.model = model_path;
    options.head = head_path;
    options.input = asset_path("video/franck.webm").string();
    options.out = fs::temp_directory_path() / "facedrive_bench_live.mp4";
    options.max_frames = 200;
    options.pipelined = state.range(0) != 0;
    app::LiveReport report;
    for (auto _ : state)
    {
        report = app::run_live(options);
    }
    const double n = static_cast<double>(report.frames);
    state.counters["frames_per_s"] = report.frames_per_second();
    const auto& s = report.stages;
    const std::pair<const char*, double> parts[] = {
        {"decode_ms", s.decode}, {"fit_ms", s.fit},         {"encode_ms", s.encode}, {"blend_ms", s.blend},
        {"render_ms", s.render}, {"compose_ms", s.compose}, {"write_ms", s.write}};
    for (const auto& [name, seconds] : parts)
    {
        state.counters[name] = 1e3 * seconds / n;
    }
}
BENCHMARK(BM_LiveChain)->Arg(1)->Arg(0)->ArgName("pipelined")->Unit(benchmark::kSecond)->Iterations(1);

} // namespace

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    prepare(argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
