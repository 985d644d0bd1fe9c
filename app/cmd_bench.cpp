// `shade bench`: a scene's speed (docs/performance.md#shade-bench). It loads the scene once,
// renders W uncounted warm-up frames, then N timed frames with the same options, and reports
// the load time, the median and minimum frame time, the throughput (triangles/s for the
// rasterizer, rays/s for the ray tracers), the BVH build time of the ray tracers and the peak
// resident memory (getrusage). Nothing is written; `--json` prints one JSON object for scripts
// (../shared/peers/side-by-side.sh reads `load_s` and `frame_ms.median`).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "cli.h"
#include "shade/path.h"
#include "shade/raster.h"
#include "shade/trace.h"

namespace shade::app {

namespace {

using Clock = std::chrono::steady_clock;

/// Peak resident set size of this process in MiB (Linux reports ru_maxrss in KiB).
double peak_rss_mb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss) / 1024.0;
}

/// A number as JSON: shortest round-trip form, `null` for what does not apply (NaN).
std::string json_number(double v) { return v == v ? exact(v) : "null"; }

/// `s` as the inside of a JSON string.
std::string json_escape(const std::string& s) {
    std::string out;
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else if (c < 0x20 || c == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += static_cast<char>(c);
        }
    }
    return out;
}

/// The median of `v` (the mean of the two middle values for an even count).
double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

class BenchCommand final : public Command {
  public:
    CLI::App* bind(CLI::App& app) override {
        auto* bench = app.add_subcommand("bench", "time a scene's frames: load time, median and minimum frame, "
                                                  "triangles/s or rays/s, peak memory");
        bench->add_option("scene", m_scene, "scene file or model")->required();
        bench->add_option("--frames", m_frames, "timed frames (default 5)")->check(number(1, 100000, true));
        bench->add_option("--warmup", m_warmup, "uncounted frames first (default 1)")->check(number(0, 100000, true));
        m_flags.bind(bench);
        bench->add_flag("--json", m_json, "print one JSON object instead of the table");
        return bench;
    }

    int run() override {
        shade::RenderOptions o;
        shade::Warnings warnings;
        const auto t_load = Clock::now();
        const shade::Scene scene = m_flags.load(m_scene, o, &warnings);
        const double load_s = seconds_since(t_load);
        if (!m_json) print_diagnostics(warnings, "warning");

        std::vector<double> frame_ms;
        double work_per_frame = 0; // triangles (raster) or rays (trace, path) of one frame
        double build_s = -1;       // BVH build of the ray tracers
        if (o.renderer == shade::Renderer::raster) {
            shade::Rasterizer raster; // warm frames: its buffers are kept from one frame to the next
            for (int i = 0; i < m_warmup + m_frames; ++i) {
                shade::RasterStats stats;
                const auto t0 = Clock::now();
                raster.render(scene, o, {}, &stats);
                const double ms = 1e3 * seconds_since(t0);
                if (i >= m_warmup) frame_ms.push_back(ms);
                work_per_frame = static_cast<double>(stats.triangles);
            }
        } else if (o.renderer == shade::Renderer::trace) {
            // The BVH is built once, timed on its own (in an arena of the frames' thread count),
            // and every frame traces with it.
            tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
            const auto t_build = Clock::now();
            const auto bvh = arena.execute([&] { return std::make_unique<shade::TraceScene>(scene); });
            build_s = seconds_since(t_build);
            for (int i = 0; i < m_warmup + m_frames; ++i) {
                shade::TraceStats stats;
                const auto t0 = Clock::now();
                shade::render_trace(*bvh, scene, o, {}, &stats);
                const double ms = 1e3 * seconds_since(t0);
                if (i >= m_warmup) frame_ms.push_back(ms);
                work_per_frame = static_cast<double>(stats.rays);
            }
        } else { // a frame of the path tracer: o.spp samples per pixel added to one tracer
            shade::PathTracer tracer(scene, o);
            build_s = tracer.build_seconds();
            for (int i = 0; i < m_warmup + m_frames; ++i) {
                const std::uint64_t rays_before = tracer.rays();
                const auto t0 = Clock::now();
                tracer.render_pass(o.spp);
                const double ms = 1e3 * seconds_since(t0);
                if (i >= m_warmup) frame_ms.push_back(ms);
                work_per_frame = static_cast<double>(tracer.rays() - rays_before);
            }
        }
        const double med = median(frame_ms), lo = *std::min_element(frame_ms.begin(), frame_ms.end());
        const double per_s = work_per_frame / (med * 1e-3);
        const bool raster = o.renderer == shade::Renderer::raster;
        const double tris_s = raster ? per_s : NAN, rays_s = raster ? NAN : per_s;
        const std::string renderer(shade::kRendererNames[static_cast<int>(o.renderer)]);
        const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();

        if (m_json) {
            std::string all;
            for (double ms : frame_ms) all += (all.empty() ? "" : ", ") + json_number(ms);
            std::printf("{\"scene\": \"%s\", \"renderer\": \"%s\", \"width\": %d, \"height\": %d, \"spp\": %d, "
                        "\"threads\": %d, \"triangles\": %zu, \"frames\": %d, \"warmup\": %d, \"load_s\": %s, "
                        "\"frame_ms\": {\"median\": %s, \"min\": %s, \"all\": [%s]}, \"triangles_per_s\": %s, "
                        "\"rays_per_s\": %s, \"bvh_build_s\": %s, \"peak_rss_mb\": %s}\n",
                        json_escape(m_scene).c_str(), renderer.c_str(), o.width, o.height, o.spp, threads,
                        scene.triangle_count(), m_frames, m_warmup, json_number(load_s).c_str(),
                        json_number(med).c_str(), json_number(lo).c_str(), all.c_str(), json_number(tris_s).c_str(),
                        json_number(rays_s).c_str(), json_number(build_s < 0 ? NAN : build_s).c_str(),
                        json_number(peak_rss_mb()).c_str());
            return kExitOk;
        }
        std::printf("scene       %s\n", m_scene.c_str());
        std::printf("render      %s, %dx%d, %d spp, %d threads, %zu triangles\n", renderer.c_str(), o.width, o.height,
                    o.spp, threads, scene.triangle_count());
        std::printf("load        %.4f s\n", load_s);
        if (build_s >= 0) std::printf("bvh build   %.4f s\n", build_s);
        std::printf("frames      %d timed after %d warm-up\n", m_frames, m_warmup);
        std::printf("frame       median %.3f ms, min %.3f ms\n", med, lo);
        if (raster)
            std::printf("throughput  %.4g triangles/s\n", tris_s);
        else
            std::printf("throughput  %.4g rays/s\n", rays_s);
        std::printf("peak RSS    %.1f MB\n", peak_rss_mb());
        return kExitOk;
    }

  private:
    std::string m_scene;
    int m_frames = 5, m_warmup = 1;
    bool m_json = false;
    RenderFlags m_flags;
};

} // namespace

std::unique_ptr<Command> make_bench_command() { return std::make_unique<BenchCommand>(); }

} // namespace shade::app
