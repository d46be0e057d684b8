// Synthesising every morph target of the ICT head (26,719 vertices; data/heads/ict.head.json) with the
// anatomical model: tissue model, factorisation and all FAP targets (anatomy::build_face_model), at 1 and
// 2 solver threads. Goal (issue 21): 20 s or less on 2 threads on the 2-core machine. Besides the wall time
// (the figure the goal is about), `cpu_s` is the process's CPU time over the build: on a machine shared
// with other work it is the steadier figure, and wall / cpu shows how busy the two threads kept the cores.
#include "anatomy/anatomy_config.hpp"
#include "anatomy/face_model_builder.hpp"
#include "head/head_description.hpp"

#include <benchmark/benchmark.h>
#include <ctime>

namespace
{

using namespace facedrive;

void build_ict_head(benchmark::State& state)
{
    const auto description = head::load_head_description(anatomy::default_anatomy_data_dir().parent_path() /
                                                         "heads/ict.head.json");
    const auto mesh = head::load_head_mesh(description);
    const auto config = anatomy::load_anatomy_config();
    anatomy::BuildOptions options;
    options.threads = static_cast<int>(state.range(0));
    std::size_t targets = 0;
    const std::clock_t cpu_start = std::clock();
    for (auto _ : state)
    {
        const auto model = anatomy::build_face_model(description, mesh, config, options);
        targets = model.targets.size();
        benchmark::DoNotOptimize(model.targets.data());
    }
    state.counters["cpu_s"] = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC /
                              static_cast<double>(state.iterations());
    state.counters["targets"] = static_cast<double>(targets);
    state.counters["vertices"] = static_cast<double>(mesh.vertex_count());
}
BENCHMARK(build_ict_head)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

} // namespace

BENCHMARK_MAIN();
