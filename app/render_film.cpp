// The renderers as the command line drives them (render_film.h).
#include "render_film.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "distributed.h"
#include "shade/path.h"
#include "shade/raster.h"
#include "shade/trace.h"

namespace shade::app {

namespace {

// The progress bar's fraction of a path-traced render: the samples done of o.spp, or the time
// passed of the time limit when that is further along.
float fraction_done(double samples, const shade::RenderOptions& o, double elapsed) {
    const double f = samples / o.spp;
    return static_cast<float>(o.time_limit > 0 ? std::max(f, elapsed / o.time_limit) : f);
}

// The summary of a path-traced render; `ranks` > 0 for a job over that many ranks.
std::string path_summary(const shade::RenderOptions& o, const shade::PathTracer& tracer, bool interrupted,
                         bool timed_out, double seconds, int ranks = 0) {
    char buf[220];
    int n = std::snprintf(buf, sizeof buf, "path tracer, depth %d, %s%d spp%s, %.3g rays (%.3g rays/s)", o.max_depth,
                          interrupted ? "interrupted after " : "", tracer.samples(),
                          timed_out ? " (time limit reached)" : "", static_cast<double>(tracer.rays()),
                          static_cast<double>(tracer.rays()) / seconds);
    if (ranks > 0 && n >= 0 && n < static_cast<int>(sizeof buf))
        std::snprintf(buf + n, sizeof buf - n, ", %d ranks", ranks);
    return buf;
}

// The path tracer in passes (docs/cli.md#the-path-tracer): each pass adds samples to every pixel
// and is sized from the last one's time to take about kPassSeconds, so the progress bar moves,
// a time limit is met closely and Ctrl-C is answered quickly; the film does not depend on the
// split. Stops when `spp` samples are in, after the pass that passes `time_limit`, or on the
// first SIGINT. The first pass always completes, so the picture has at least one sample.
shade::Film render_progressive(const shade::Scene& scene, const shade::RenderOptions& o, Progress& progress,
                               std::string& work, shade::ValueImage* variance) {
    using Clock = std::chrono::steady_clock;
    constexpr double kPassSeconds = 0.35;
    constexpr int kMaxGrowth = 8; // a pass takes at most this many times the last one's samples
    shade::PathTracer tracer(scene, o);
    const auto start = Clock::now(); // sampling time: the BVH build is not counted
    const auto elapsed = [&] { return seconds_since(start); };
    const int total = o.spp;
    int pass = 1;              // samples per pixel of the next pass
    double sample_seconds = 0; // one sample per pixel, as the last pass measured it
    double rays_per_second = 0;
    bool interrupted = false, timed_out = false;
    const auto fraction = [&](double samples) { return fraction_done(samples, o, elapsed()); };
    const auto detail = [&](double samples) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%.0f/%d spp  %.3g rays/s", samples, total, rays_per_second);
        return std::string(buf);
    };
    while (tracer.samples() < total) {
        int count = std::min(pass, total - tracer.samples());
        if (o.time_limit > 0 && sample_seconds > 0) // the pass that reaches the limit ends near it
            count = static_cast<int>(
                std::clamp(std::ceil((o.time_limit - elapsed()) / sample_seconds), 1.0, static_cast<double>(count)));
        const int before = tracer.samples();
        const std::uint64_t rays_before = tracer.rays();
        const double t0 = elapsed();
        const bool completed = tracer.render_pass(
            count,
            [&](float f) {
                const double done = before + static_cast<double>(f) * count;
                progress(fraction(done), detail(done));
            },
            before > 0 ? &g_interrupted : nullptr);
        const double dt = std::max(elapsed() - t0, 1e-9);
        if (!completed || g_interrupted.load()) {
            interrupted = true;
            break;
        }
        sample_seconds = dt / count;
        rays_per_second = static_cast<double>(tracer.rays() - rays_before) / dt;
        progress(fraction(tracer.samples()), detail(tracer.samples()));
        if (o.time_limit > 0 && elapsed() >= o.time_limit) {
            timed_out = tracer.samples() < total;
            break;
        }
        pass = static_cast<int>(
            std::clamp(std::round(kPassSeconds / sample_seconds), 1.0, static_cast<double>(count) * kMaxGrowth));
    }
    work = path_summary(o, tracer, interrupted, timed_out, std::max(elapsed(), 1e-9));
    if (variance) *variance = tracer.variance();
    return tracer.film();
}

// The path tracer over the ranks of a job (docs/distributed.md): block k of kBlockSamples
// samples goes to rank k mod R; in each round every rank renders one block, and rank 0 adds the
// blocks of the round in block order (its own first, then one from each rank, received one at a
// time so it holds at most two), which is exactly what a single process adds. Rank 0 decides
// after each round whether to stop (all samples in, --time passed, Ctrl-C) and tells every rank,
// so all stop after the same block. Only rank 0's film and summary are meaningful.
shade::Film render_path_job(const shade::Scene& scene, const shade::RenderOptions& o, Progress& progress,
                            std::string& work, shade::ValueImage* variance) {
    using Clock = std::chrono::steady_clock;
    namespace app = shade::app;
    constexpr int B = shade::PathTracer::kBlockSamples;
    shade::PathTracer tracer(scene, o);
    const auto start = Clock::now();
    const auto elapsed = [&] { return seconds_since(start); };
    const int rank = app::cluster_rank(), ranks = app::cluster_size();
    const int total = o.spp, blocks = (total + B - 1) / B;
    const auto block_samples = [&](int k) { return std::min(B, total - k * B); };
    bool interrupted = false, timed_out = false;
    shade::BlockSums mine, theirs;
    for (int round = 0;; ++round) {
        const int k = round * ranks + rank;
        on_every_rank([&] {
            if (k < blocks) mine = tracer.render_block(k, block_samples(k));
        });
        if (rank == 0) {
            tracer.add_block(mine);
            for (int r = 1; r < ranks && round * ranks + r < blocks; ++r) {
                const int kk = round * ranks + r;
                theirs.first = kk * B;
                theirs.count = block_samples(kk);
                theirs.sum.resize(mine.sum.size());
                theirs.sum_sq.resize(mine.sum_sq.size());
                theirs.hits.resize(mine.hits.size());
                app::cluster_recv(r, theirs.sum.data(), theirs.sum.size() * sizeof(double));
                app::cluster_recv(r, theirs.sum_sq.data(), theirs.sum_sq.size() * sizeof(double));
                app::cluster_recv(r, theirs.hits.data(), theirs.hits.size() * sizeof(double));
                app::cluster_recv(r, &theirs.rays, sizeof theirs.rays);
                tracer.add_block(theirs);
            }
            char buf[96];
            std::snprintf(buf, sizeof buf, "%d/%d spp  %d ranks  %.3g rays/s", tracer.samples(), total, ranks,
                          static_cast<double>(tracer.rays()) / std::max(elapsed(), 1e-9));
            progress(fraction_done(tracer.samples(), o, elapsed()), buf);
        } else if (k < blocks) {
            app::cluster_send(0, mine.sum.data(), mine.sum.size() * sizeof(double));
            app::cluster_send(0, mine.sum_sq.data(), mine.sum_sq.size() * sizeof(double));
            app::cluster_send(0, mine.hits.data(), mine.hits.size() * sizeof(double));
            app::cluster_send(0, &mine.rays, sizeof mine.rays);
        }
        bool stop = (round + 1) * ranks >= blocks;
        if (rank == 0 && !stop) {
            if (g_interrupted.load())
                interrupted = stop = true;
            else if (o.time_limit > 0 && elapsed() >= o.time_limit)
                timed_out = stop = true;
        }
        if (app::cluster_broadcast(stop)) break;
    }
    work = path_summary(o, tracer, interrupted, timed_out, std::max(elapsed(), 1e-9), ranks);
    if (variance) *variance = tracer.variance();
    return tracer.film();
}

} // namespace

// Render with the chosen renderer; `work` describes what was done and how many samples, for the
// summary. `variance` (path tracer only) receives the variance of the mean per pixel.
// With `job`, the path tracer splits its samples over the ranks of an MPI job.
shade::Film render_film(const shade::Scene& scene, const shade::RenderOptions& o, Progress& progress, std::string& work,
                        shade::ValueImage* variance, bool job, shade::Rasterizer* raster) {
    const auto t0 = std::chrono::steady_clock::now();
    const shade::ProgressFn report = [&](float f) { progress(f); };
    if (o.renderer == shade::Renderer::path)
        return job && shade::app::cluster_distributed() ? render_path_job(scene, o, progress, work, variance)
                                                        : render_progressive(scene, o, progress, work, variance);
    if (o.renderer == shade::Renderer::trace) {
        shade::TraceStats stats;
        shade::Film f = shade::render_trace(scene, o, report, &stats);
        const double s = seconds_since(t0);
        char buf[160];
        std::snprintf(buf, sizeof buf, "ray tracer, depth %d, %.3g rays (%.3g rays/s), %d spp", o.max_depth,
                      static_cast<double>(stats.rays), static_cast<double>(stats.rays) / s, o.spp);
        work = buf;
        return f;
    }
    work =
        std::string(shade::kShadingNames[static_cast<int>(o.shading)]) + " shading, " + std::to_string(o.spp) + " spp";
    if (!raster) return shade::render_raster(scene, o, report);
    raster->render(scene, o, report);
    return raster->release_film();
}

// Rank 0 takes the other ranks' tiles of a frame rendered in parts (RenderOptions::tile_stride):
// a value whose bits are not all zero (+0.0, what a rank holds where it did not render) comes
// from the rank that rendered it, copied bit for bit (-0.0 included), so the picture is the
// single process's.
void gather_tiles(shade::Film& film) {
    static_assert(sizeof(shade::Rgb) == 3 * sizeof(float));
    const int rank = shade::app::cluster_rank(), ranks = shade::app::cluster_size();
    const std::size_t n = film.pixels.size();
    float* pixels = reinterpret_cast<float*>(film.pixels.data());
    if (rank != 0) {
        shade::app::cluster_send(0, pixels, 3 * n * sizeof(float));
        if (!film.alpha.empty()) shade::app::cluster_send(0, film.alpha.data(), n * sizeof(float));
        return;
    }
    auto take = [](float* dst, const std::vector<float>& src) {
        for (std::size_t i = 0; i < src.size(); ++i) {
            std::uint32_t bits;
            std::memcpy(&bits, &src[i], sizeof bits);
            if (bits != 0) dst[i] = src[i];
        }
    };
    std::vector<float> buf;
    for (int r = 1; r < ranks; ++r) {
        buf.resize(3 * n);
        shade::app::cluster_recv(r, buf.data(), buf.size() * sizeof(float));
        take(pixels, buf);
        if (!film.alpha.empty()) {
            buf.resize(n);
            shade::app::cluster_recv(r, buf.data(), buf.size() * sizeof(float));
            take(film.alpha.data(), buf);
        }
    }
}
} // namespace shade::app
