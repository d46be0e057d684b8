// Blending FAP frames into an ICT-sized head: the packed active-target loop (afm::FapBlender::apply)
// against the naive loop over every target and every vertex (afm::blend_all_targets), in the same run.
// The model is FACEDRIVE_BENCH_AFM (a real .afm.glb) when set, else a synthetic model with the ICT head's
// 26,719 vertices and 60 FAP targets. Frames come from the real Xface anger.fap stream.
#include "afm/blend.hpp"
#include "afm/gltf_io.hpp"
#include "afm/synthetic.hpp"
#include "core/assets.hpp"
#include "mpeg4/fap_file.hpp"

#include <benchmark/benchmark.h>
#include <cstdlib>
#include <ctime>

namespace
{

using namespace facedrive;

const afm::FaceModel& bench_model()
{
    static const afm::FaceModel model = []
    {
        if (const char* path = std::getenv("FACEDRIVE_BENCH_AFM"))
        {
            return afm::read_face_model_glb(path);
        }
        afm::SyntheticModelOptions options;
        options.rings = 151; // 2 + 150 * 178 = 26,702 vertices, about the ICT head's 26,719
        options.segments = 178;
        options.bump_radius = 0.5f; // each target moves ~6% of the vertices
        options.faps.clear();
        for (int f = 3; f <= 68; ++f)
        {
            if (f != 23 && f != 24 && f != 25 && f != 26 && f != 48 && f != 49 && f != 50 &&
                options.faps.size() < 60)
            {
                options.faps.push_back(f);
            }
        }
        return afm::make_synthetic_face_model(options);
    }();
    return model;
}

std::vector<afm::FramePose> bench_poses(std::size_t max_active)
{
    const auto fap = mpeg4::read_fap_file(asset_path("fap/anger.fap"));
    afm::FapBlender blender(bench_model());
    std::vector<afm::FramePose> poses;
    for (const auto& frame : fap.sequence.frames)
    {
        auto pose = blender.pose(frame);
        std::size_t active = 0;
        for (auto& w : pose.weights)
        {
            if (w != 0.0f && ++active > max_active)
            {
                w = 0.0f;
            }
        }
        pose.head_rotation = pose.left_eye_rotation = pose.right_eye_rotation =
            Eigen::Quaternionf::Identity();
        poses.push_back(std::move(pose));
    }
    return poses;
}

void report(benchmark::State& state, const std::vector<afm::FramePose>& poses)
{
    std::size_t active = 0;
    for (const auto& p : poses)
    {
        for (const float w : p.weights)
        {
            active += w != 0.0f;
        }
    }
    state.counters["frames/s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["active_targets"] = static_cast<double>(active) / static_cast<double>(poses.size());
    state.counters["vertices"] = static_cast<double>(bench_model().neutral.positions.cols());
    state.counters["targets"] = static_cast<double>(bench_model().targets.size());
}

void BM_BlendActiveTargets(benchmark::State& state)
{
    const auto poses = bench_poses(static_cast<std::size_t>(state.range(0)));
    const afm::FapBlender blender(bench_model());
    Eigen::Matrix3Xf positions;
    std::size_t i = 0;
    for (auto _ : state)
    {
        blender.apply(poses[i++ % poses.size()], positions);
        benchmark::DoNotOptimize(positions.data());
        benchmark::ClobberMemory();
    }
    report(state, poses);
}

void BM_BlendNaiveAllTargets(benchmark::State& state)
{
    const auto poses = bench_poses(static_cast<std::size_t>(state.range(0)));
    Eigen::Matrix3Xf positions = bench_model().neutral.positions;
    std::size_t i = 0;
    for (auto _ : state)
    {
        afm::blend_all_targets(bench_model(), poses[i++ % poses.size()], positions);
        benchmark::DoNotOptimize(positions.data());
        benchmark::ClobberMemory();
    }
    report(state, poses);
}

void BM_BlendActiveWithNormals(benchmark::State& state)
{
    const auto poses = bench_poses(static_cast<std::size_t>(state.range(0)));
    const afm::FapBlender blender(bench_model());
    Eigen::Matrix3Xf positions;
    Eigen::Matrix3Xf normals;
    std::size_t i = 0;
    for (auto _ : state)
    {
        blender.apply(poses[i++ % poses.size()], positions, &normals);
        benchmark::DoNotOptimize(normals.data());
        benchmark::ClobberMemory();
    }
    report(state, poses);
}

// With the head turned (as a tracked stream's FAPs 48-50 turn it): apply() rotates every vertex and normal
// on the processor; apply_local() leaves the rotation to the renderer's model matrix (head_transform).
// Counter x_vs_apply: apply's processor time per frame over this one's, measured first in this process
// (processor time of the benchmark thread, steadier than wall time on a loaded machine).
double apply_with_turn_seconds = 0.0;

double thread_cpu_seconds()
{
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<afm::FramePose> turned(std::vector<afm::FramePose> poses)
{
    for (std::size_t i = 0; i < poses.size(); ++i)
    {
        poses[i].head_rotation = afm::head_rotation(3000.0 + 10.0 * static_cast<double>(i), -8000.0, 1500.0);
    }
    return poses;
}

// Arg 0: apply() (the peer, run first); 1: apply_local() + head_transform().
void BM_BlendWithNormalsHeadTurned(benchmark::State& state)
{
    const bool as_matrix = state.range(0) != 0;
    const auto poses = turned(bench_poses(1000));
    const afm::FapBlender blender(bench_model());
    Eigen::Matrix3Xf positions, normals;
    std::size_t i = 0;
    const double start = thread_cpu_seconds();
    for (auto _ : state)
    {
        const auto& pose = poses[i++ % poses.size()];
        if (as_matrix)
        {
            blender.apply_local(pose, positions, &normals);
            benchmark::DoNotOptimize(blender.head_transform(pose).matrix().data());
        }
        else
        {
            blender.apply(pose, positions, &normals);
        }
        benchmark::DoNotOptimize(normals.data());
        benchmark::ClobberMemory();
    }
    const double seconds = (thread_cpu_seconds() - start) / static_cast<double>(state.iterations());
    report(state, poses);
    if (!as_matrix)
    {
        apply_with_turn_seconds = seconds;
    }
    else if (apply_with_turn_seconds > 0 && seconds > 0)
    {
        state.counters["x_vs_apply"] = apply_with_turn_seconds / seconds;
    }
}

// Arg: at most this many active targets per frame (1000: all that anger.fap sets).
BENCHMARK(BM_BlendActiveTargets)->Arg(1000)->Arg(10);
BENCHMARK(BM_BlendNaiveAllTargets)->Arg(1000)->Arg(10);
BENCHMARK(BM_BlendActiveWithNormals)->Arg(1000);
BENCHMARK(BM_BlendWithNormalsHeadTurned)->Arg(0)->Arg(1)->ArgName("as_matrix");

} // namespace

BENCHMARK_MAIN();
