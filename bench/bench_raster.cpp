// Whole-frame rasterizer benchmarks. The headline case (issue #2): 1920x1080, Newell's teapot
// tessellated to 1,000,000 triangles, four lights (directional, two points, a spot),
// per-pixel (Phong) Blinn-Phong shading, 1 sample per pixel. Counters: ms per frame and
// triangles per second. Scene building is outside the timed loop.
#include <benchmark/benchmark.h>

#include "bench_scene.h"

#include "shade/raster.h"

using namespace shade;

namespace {

Scene teapot_scene(int subdivisions) {
    Scene s;
    s.camera.position = {0, 3.2f, 7.5f};
    s.camera.look_at = {0, 1.4f, 0};
    s.camera.fov = radians(40);
    s.ambient = {0.05f, 0.05f, 0.05f};
    bench::add_four_lights(s);
    s.materials.push_back(bench::porcelain());
    s.meshes.push_back(make_teapot(subdivisions));
    s.objects.push_back({"teapot", 0, 0, {}});
    return s;
}

void run(benchmark::State& state, int subdivisions, ShadingFrequency shading, int spp, bool warm = true) {
    const Scene scene = teapot_scene(subdivisions);
    RenderOptions o;
    o.width = 1920;
    o.height = 1080;
    o.shading = shading;
    o.spp = spp;
    o.threads = static_cast<int>(state.range(0));
    RasterStats stats;
    Rasterizer raster; // warm frames: its buffers are kept from one to the next
    for (auto _ : state) {
        if (!warm) raster = Rasterizer{}; // every buffer allocated (and page-faulted) again, as one CLI frame
        const Film& f = raster.render(scene, o, {}, &stats);
        benchmark::DoNotOptimize(f.pixels.data());
    }
    const double frames = static_cast<double>(state.iterations());
    state.counters["triangles"] = static_cast<double>(stats.triangles);
    state.counters["tris_per_s"] =
        benchmark::Counter(static_cast<double>(stats.triangles) * frames, benchmark::Counter::kIsRate);
    state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}

// 32 patches x 125^2 quads x 2 = 1,000,000 triangles.
void BM_Teapot1M_1080p_Phong(benchmark::State& s) { run(s, 125, ShadingFrequency::phong, 1); }
void BM_Teapot1M_1080p_Phong_Cold(benchmark::State& s) { run(s, 125, ShadingFrequency::phong, 1, false); }
void BM_Teapot1M_1080p_Gouraud(benchmark::State& s) { run(s, 125, ShadingFrequency::gouraud, 1); }
void BM_Teapot1M_1080p_Flat(benchmark::State& s) { run(s, 125, ShadingFrequency::flat, 1); }
void BM_Teapot4k_1080p_Phong_16spp(benchmark::State& s) { run(s, 8, ShadingFrequency::phong, 16); }

} // namespace

// Argument: thread count (0 = all hardware threads).
BENCHMARK(BM_Teapot1M_1080p_Phong)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Teapot1M_1080p_Phong_Cold)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Teapot1M_1080p_Gouraud)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Teapot1M_1080p_Flat)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Teapot4k_1080p_Phong_16spp)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
