// AAM training time (issue 4) for the two reference commands: `train --images faces/cootes --scheme
// cootes58` and `train --video franck.webm --auto` (40 frames chosen from 400 candidates). One iteration
// each: training is seconds, not microseconds.
#include "core/assets.hpp"
#include "pipeline/training_pipeline.hpp"

#include <benchmark/benchmark.h>

namespace
{
using namespace facedrive;

void bm_train_cootes58(benchmark::State& state)
{
    for (auto _ : state)
    {
        const aam::AamModel model = pipeline::train_from_annotated_images(
            asset_path("faces/cootes"), "cootes58", pipeline::PipelineOptions{});
        benchmark::DoNotOptimize(model.levels.size());
    }
}
BENCHMARK(bm_train_cootes58)->Unit(benchmark::kSecond)->Iterations(1);

void bm_train_franck_auto(benchmark::State& state)
{
    for (auto _ : state)
    {
        const aam::AamModel model =
            pipeline::train_from_video_auto(asset_path("video/franck.webm"), pipeline::PipelineOptions{});
        benchmark::DoNotOptimize(model.levels.size());
    }
}
BENCHMARK(bm_train_franck_auto)->Unit(benchmark::kSecond)->Iterations(1);

} // namespace

BENCHMARK_MAIN();
