// Whole-frame ray-tracer benchmark (issue #3): 1920x1080, a ~100k-triangle mesh (Newell's teapot
// at 40 subdivisions: 102,400 triangles), a mirror sphere, a glass sphere (ior 1.5), a ground
// plane, one directional, two point and one spot light with shadows, max depth 5, 1 sample per
// pixel. Counters: rays per second (camera, secondary and shadow rays) and ms per frame.
#include <benchmark/benchmark.h>

#include "bench_scene.h"

#include "shade/trace.h"

using namespace shade;

namespace {

Scene trace_scene() {
    Scene s;
    s.camera.position = {0, 3.5f, 9};
    s.camera.look_at = {0, 1.2f, 0};
    s.camera.fov = radians(45);
    s.ambient = {0.03f, 0.03f, 0.03f};
    s.environment.color = {0.3f, 0.4f, 0.55f};
    bench::add_four_lights(s);
    Material mirror;
    mirror.diffuse = mirror.ambient = {0, 0, 0};
    mirror.reflection = {0.9f, 0.9f, 0.9f};
    Material glass;
    glass.diffuse = glass.ambient = {0, 0, 0};
    glass.reflection = glass.transmission = {1, 1, 1};
    glass.fresnel = FresnelMode::dielectric;
    glass.ior = 1.5f;
    Material floor;
    floor.model = ReflectionModel::lambert;
    floor.diffuse = floor.ambient = {0.6f, 0.6f, 0.6f};
    s.materials = {bench::porcelain(), mirror, glass, floor};
    s.meshes.push_back(make_teapot(40));
    s.meshes.push_back(make_sphere(1, 64));
    s.meshes.push_back(make_plane(40));
    s.objects.push_back({"teapot", 0, 0, {}, 0});
    s.objects.push_back({"mirror ball", 1, 1, translate({-3, 1, 0.5f}), 1.0f});
    s.objects.push_back({"glass ball", 1, 2, translate({3, 1, 1}), 1.0f});
    s.objects.push_back({"floor", 2, 3, {}, 0});
    return s;
}

void BM_Trace_100k_1080p_Depth5(benchmark::State& state) {
    const Scene scene = trace_scene();
    RenderOptions o;
    o.width = 1920;
    o.height = 1080;
    o.max_depth = 5;
    o.threads = static_cast<int>(state.range(0));
    TraceStats stats;
    for (auto _ : state) {
        Film f = render_trace(scene, o, {}, &stats);
        benchmark::DoNotOptimize(f.pixels.data());
    }
    state.counters["triangles"] = static_cast<double>(scene.triangle_count());
    state.counters["rays_per_frame"] = static_cast<double>(stats.rays);
    state.counters["rays_per_s"] = benchmark::Counter(
        static_cast<double>(stats.rays) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

} // namespace

BENCHMARK(BM_Trace_100k_1080p_Depth5)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
