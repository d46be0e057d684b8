// Frames per second of the offscreen renderer on the ICT head (26,719 vertices, 52,220 triangles) at
// 640x640, the player's head panel: per frame the vertex positions and normals are uploaded and the image
// read back. The anti-aliasing variants run in the same process against the named peer, 2x supersampling
// read back whole and area-averaged on the CPU (Downsample::Cpu, the renderer's path before issue 21):
// 2x supersampling averaged on the GPU, 4x multisampling, none, and one sample per pixel with the edges
// smoothed afterwards on the CPU. Counters: fps, and x_vs_cpu_ss2 (the
// variant's frame rate over the peer's).
#include "core/assets.hpp"
#include "head/mesh_geometry.hpp"
#include "head/mesh_io.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <chrono>
#include <map>
#include <sys/resource.h>

using namespace facedrive;

namespace
{
enum Variant : int
{
    CpuSupersample2,
    GpuSupersample2,
    Multisample4,
    NoAntialiasing,
    SmoothedEdges, // one sample per pixel, edges smoothed on the CPU afterwards (render/edge_smoothing.hpp)
};

// Processor time of the whole process (every thread, so llvmpipe's rasteriser threads too): on a shared
// machine the wall time says more about the neighbours than about the renderer.
double process_cpu_seconds()
{
    rusage usage{};
    ::getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

std::map<int, double>& cpu_seconds_per_frame()
{
    static std::map<int, double> seconds;
    return seconds;
}

std::map<int, double>& seconds_per_frame()
{
    static std::map<int, double> seconds;
    return seconds;
}

void render_ict(benchmark::State& state)
{
    static const auto mesh = head::load_mesh(asset_path("heads/ict/generic_neutral_mesh.obj"));
    static const Eigen::Matrix3Xf normals = []
    {
        Eigen::Matrix3Xf n;
        head::compute_normals(mesh.positions, mesh.triangles, n);
        return n;
    }();
    const auto variant = static_cast<Variant>(state.range(0));
    render::RenderOptions options;
    options.width = 640;
    options.height = 640;
    options.supersample = variant == CpuSupersample2 || variant == GpuSupersample2 ? 2 : 1;
    options.downsample = variant == CpuSupersample2 ? render::Downsample::Cpu : render::Downsample::Gpu;
    options.multisample = variant == Multisample4 ? 4 : 0;
    options.smooth_edges = variant == SmoothedEdges;
    render::MeshRenderer renderer(options);
    renderer.set_mesh(mesh);
    renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 640, 640, 0.9f));
    Eigen::Matrix3Xf positions = mesh.positions;
    cv::Mat image;
    int frame = 0;
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_seconds();
    for (auto _ : state)
    {
        positions.row(1).array() += (frame++ % 2 == 0 ? 0.01f : -0.01f);
        renderer.update_positions(positions, &normals);
        renderer.render(image);
        benchmark::DoNotOptimize(image.data);
    }
    state.counters["fps"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    // The ratio against the peer, measured first in this process (wall time per frame).
    const double per_frame = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
                             static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
    const double cpu_per_frame =
        (process_cpu_seconds() - cpu_start) /
        static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
    state.counters["cpu_ms"] = 1e3 * cpu_per_frame;
    auto& seconds = seconds_per_frame();
    seconds[variant] = per_frame;
    if (seconds.contains(CpuSupersample2) && per_frame > 0)
    {
        state.counters["x_vs_cpu_ss2"] = seconds[CpuSupersample2] / per_frame;
    }
    auto& cpu_seconds = cpu_seconds_per_frame();
    cpu_seconds[variant] = cpu_per_frame;
    if (cpu_seconds.contains(CpuSupersample2) && cpu_per_frame > 0)
    {
        state.counters["cpu_x_vs_cpu_ss2"] = cpu_seconds[CpuSupersample2] / cpu_per_frame;
    }
}

void render_ict_buffers(benchmark::State& state)
{
    const auto mesh = head::load_mesh(asset_path("heads/ict/generic_neutral_mesh.obj"));
    render::RenderOptions options;
    render::MeshRenderer renderer(options);
    renderer.set_mesh(mesh);
    renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 640, 480, 0.9f));
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(renderer.render_buffers().triangle_id.data);
    }
    state.counters["fps"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
} // namespace

BENCHMARK(render_ict)
    ->Arg(CpuSupersample2)
    ->Arg(GpuSupersample2)
    ->Arg(Multisample4)
    ->Arg(NoAntialiasing)
    ->Arg(SmoothedEdges)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(render_ict_buffers)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
