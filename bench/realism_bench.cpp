// Realism of the anatomical model (issue 17): builds the ICT head's morph targets once
// (anatomy::build_face_model, as `facedrive build-head` does) and scores them against the 16 scanned ICT
// blendshapes (anatomy/target_realism.hpp, data/anatomy/scan_targets.json). Counters: the mean and lowest
// cosine similarity over the scans and the cosine of each scan (goal: mean >= 0.75, none below 0.5). The
// time is the build's; `facedrive compare-targets` draws the same comparison.
#include "anatomy/anatomy_config.hpp"
#include "anatomy/anatomy_input.hpp"
#include "anatomy/face_model_builder.hpp"
#include "anatomy/target_realism.hpp"
#include "core/assets.hpp"
#include "head/head_description.hpp"
#include "head/mesh_io.hpp"

#include <algorithm>
#include <benchmark/benchmark.h>

namespace
{

using namespace facedrive;

void ict_realism(benchmark::State& state)
{
    const auto map = anatomy::load_scan_correspondences(anatomy::default_scan_correspondences_path());
    const auto description = head::load_head_description(data_root() / map.head);
    const auto mesh = head::load_head_mesh(description);
    const auto config = anatomy::load_anatomy_config();
    const auto skin = anatomy::anatomy_input(description, mesh).skin;
    std::vector<Eigen::Matrix3Xf> scans;
    head::MeshLoadOptions load;
    load.compute_missing_normals = false;
    for (const auto& c : map.scans)
    {
        const auto scan = head::load_obj(asset_path("heads/ict/expressions") / (c.scan + ".obj"), load);
        scans.emplace_back(description.frame.rotation.cast<float>() * (scan.positions - mesh.positions));
    }
    afm::FaceModel model;
    for (auto _ : state)
    {
        model = anatomy::build_face_model(description, mesh, config);
        benchmark::DoNotOptimize(model.targets.data());
    }
    double sum = 0, lowest = 1;
    for (std::size_t k = 0; k < map.scans.size(); ++k)
    {
        const auto score = anatomy::score_against_scan(model, map.scans[k], scans[k], skin);
        state.counters[map.scans[k].scan] = score.cosine;
        sum += score.cosine;
        lowest = std::min(lowest, score.cosine);
    }
    state.counters["mean_cosine"] = sum / static_cast<double>(std::max<std::size_t>(1, map.scans.size()));
    state.counters["lowest_cosine"] = lowest;
}
BENCHMARK(ict_realism)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

} // namespace

BENCHMARK_MAIN();
