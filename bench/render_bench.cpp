// Frames per second of the offscreen renderer on the ICT head (26,719 vertices, 52,220 triangles) at
// 640x480: per frame the vertex positions are uploaded (normals recomputed) and the image read back.
#include "core/assets.hpp"
#include "head/mesh_geometry.hpp"
#include "head/mesh_io.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"

#include <benchmark/benchmark.h>

using namespace facedrive;

namespace
{
void render_ict(benchmark::State& state)
{
    const auto mesh = head::load_mesh(asset_path("heads/ict/generic_neutral_mesh.obj"));
    render::RenderOptions options;
    options.width = 640;
    options.height = 480;
    options.supersample = static_cast<int>(state.range(0));
    render::MeshRenderer renderer(options);
    renderer.set_mesh(mesh);
    renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 640, 480, 0.9f));
    Eigen::Matrix3Xf positions = mesh.positions;
    int frame = 0;
    for (auto _ : state)
    {
        positions.row(1).array() += (frame++ % 2 == 0 ? 0.01f : -0.01f);
        renderer.update_positions(positions);
        benchmark::DoNotOptimize(renderer.render().data);
    }
    state.counters["fps"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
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

BENCHMARK(render_ict)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(render_ict_buffers)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
