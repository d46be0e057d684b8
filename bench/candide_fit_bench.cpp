// Candide-3 landmark fit per frame (what the FAP encoder and fit-candide run): iBUG-68 on a real face.
#include "candide/fit.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "core/assets.hpp"

#include <benchmark/benchmark.h>

namespace
{

void bm_fit_ibug68(benchmark::State& state)
{
    using namespace facedrive;
    const auto model = candide::load_default_model();
    const auto scheme = candide::load_scheme("ibug68");
    const auto landmarks = facedrive::read_pts(asset_path("faces/others/einstein.pts"));
    candide::LandmarkFitter fitter(model, scheme);
    for (auto _ : state)
    {
        auto result = fitter.fit(landmarks);
        benchmark::DoNotOptimize(result.rms_px);
    }
}
BENCHMARK(bm_fit_ibug68)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
