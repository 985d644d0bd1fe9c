// The `shade` command line: flags -> RenderOptions -> library calls -> exit code. It binds
// flags and reports; it holds no rendering logic. Exit codes (docs/cli.md): 0 success,
// 1 bad input or failure, 2 bad usage, 3 `shade compare` found the images differ beyond the
// threshold; a second Ctrl-C during a path-traced render ends it by SIGINT (130 in a shell).
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <variant>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include "distributed.h"
#include "plot.h"
#include "shade/compare.h"
#include "shade/io.h"
#include "shade/path.h"
#include "shade/raster.h"
#include "shade/trace.h"
#include "shade/version.h"
#include "sheet.h"

namespace {

constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2, kExitDifferent = 3;

template <std::size_t N> std::vector<std::string> names(const std::string_view (&n)[N]) {
    return {std::begin(n), std::end(n)};
}
template <class E, std::size_t N> E enum_of(const std::string& s, const std::string_view (&n)[N]) {
    return static_cast<E>(shade::find_name(s, n));
}

// A number that is finite and >= 0 (CLI::Range lets NaN through).
const CLI::Validator kFiniteNonNegative(
    [](std::string& s) {
        double d = 0;
        if (!CLI::detail::lexical_cast(s, d) || !std::isfinite(d) || d < 0)
            return "expected a finite number >= 0, found '" + s + "'";
        return std::string();
    },
    "NUMBER >= 0");

// Marks "not chosen by the scene file" in the options handed to the loader, resolved once the
// flags have been applied and the renderer is known.
constexpr int kUnset = -1;

// The `--aov` view that is the path tracer's own: the variance of its mean per pixel.
constexpr std::string_view kVarianceAov = "variance";

template <class... F> struct Overload : F... { using F::operator()...; };
template <class... F> Overload(F...) -> Overload<F...>;

void print_diagnostics(const std::vector<shade::Diagnostic>& ds, const char* level) {
    for (const auto& d : ds) std::cerr << "shade: " << level << ": " << d.to_string() << "\n";
}

// The exit code and message of a failure, as main() reports it (`message` ends with a newline).
int describe_error(std::exception_ptr e, std::string& message) {
    try {
        std::rethrow_exception(e);
    } catch (const CLI::ValidationError& x) {
        message = std::string("shade: error: ") + x.what() + "\n";
        return kExitUsage;
    } catch (const shade::InputError& x) {
        message.clear();
        for (const auto& d : x.diagnostics()) message += "shade: error: " + d.to_string() + "\n";
        return kExitFailure;
    } catch (const std::bad_alloc&) {
        message = "shade: error: out of memory\n";
        return kExitFailure;
    } catch (const std::exception& x) {
        message = std::string("shade: error: ") + x.what() + "\n";
        return kExitFailure;
    }
}

// A failure every rank of a job agreed on (docs/distributed.md): rank 0 prints the message of
// the first rank that failed, every rank exits with the code.
struct JobFailure {
    int code;
    std::string message;
};

// Collective under MPI: every rank reports whether it failed; when any did, every rank throws
// the same JobFailure. A plain run throws its own failure as is.
void agree(std::exception_ptr failure) {
    std::string message;
    int code = failure ? describe_error(failure, message) : kExitOk;
    if (!shade::app::cluster_distributed()) {
        if (failure) std::rethrow_exception(failure);
        return;
    }
    int from = 0;
    code = shade::app::cluster_agree(code, message, from);
    const std::string prefix = "shade: error: ";
    if (from != 0 && message.starts_with(prefix))
        message.insert(prefix.size(),
                       "rank " + std::to_string(from) + " of " + std::to_string(shade::app::cluster_size()) + ": ");
    if (code != kExitOk) throw JobFailure{code, message};
}

// Runs `f` on every rank, then agree()s on whether it failed anywhere.
template <class F> void on_every_rank(F&& f) {
    std::exception_ptr failure;
    try {
        f();
    } catch (const JobFailure&) {
        throw; // already agreed by every rank inside `f`
    } catch (...) {
        failure = std::current_exception();
    }
    agree(failure);
}

// A progress bar with ETA on stderr, drawn only when stderr is a terminal, at most 20 times a
// second. Called from one thread at a time.
class Progress {
  public:
    explicit Progress(bool enabled) : m_enabled(enabled), m_start(std::chrono::steady_clock::now()) {}
    bool enabled() const { return m_enabled; }
    /// `f`: the fraction done, 0..1; `detail` follows the bar (e.g. samples and rays/s).
    void operator()(float f, const std::string& detail = {}) {
        if (!m_enabled) return;
        const auto now = std::chrono::steady_clock::now();
        if (f < 1 && now - m_drawn < std::chrono::milliseconds(50)) return;
        m_drawn = now;
        f = std::clamp(f, 0.0f, 1.0f);
        const double t = std::chrono::duration<double>(now - m_start).count();
        const int width = 30, filled = static_cast<int>(f * width);
        const double eta = f > 0 ? t * (1 - f) / f : 0;
        const int n = std::fprintf(stderr, "\r[%-*s] %3d%%  %sETA %5.1f s", width, std::string(filled, '#').c_str(),
                                   static_cast<int>(f * 100), detail.empty() ? "" : (detail + "  ").c_str(), eta);
        m_columns = std::max(m_columns, n);
        std::fflush(stderr);
    }
    void finish() {
        if (m_enabled) std::fprintf(stderr, "\r%*s\r", m_columns, "");
    }

  private:
    bool m_enabled;
    std::chrono::steady_clock::time_point m_start, m_drawn{};
    int m_columns = 0;
};

// SIGINT during a path-traced render (docs/cli.md#interrupting-a-path-traced-render): the first
// sets the flag (the render stops after the passes done so far and the picture is written) and
// gives SIGINT back its default action, so a second one ends the process at once.
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs a lock-free flag");
extern "C" void on_sigint(int) {
    g_interrupted.store(true);
    std::signal(SIGINT, SIG_DFL);
}

// The flags every rendering command shares, bound to RenderOptions field by field: a flag given
// on the command line overrides the scene file's setting.
struct RenderFlags {
    int width = 0, height = 0, spp = 1, threads = 0, max_depth = 5, light_samples = 16;
    float exposure = 0, white = 0, aperture = 0, focus_distance = 0;
    double time_limit = 0;
    std::uint32_t seed = 0;
    std::string shading, tonemap, lighting, cull, two_sided, renderer, dither, model, path_sampling;
    std::vector<std::string> sets;
    bool allow_outside_paths = false, no_russian_roulette = false;
    CLI::Option *o_width, *o_height, *o_shading, *o_spp, *o_threads, *o_exposure, *o_tonemap, *o_white, *o_lighting,
        *o_cull, *o_two_sided, *o_renderer, *o_depth, *o_light_samples, *o_seed, *o_dither, *o_model, *o_time,
        *o_path_sampling, *o_no_rr, *o_aperture, *o_focus;

    void bind(CLI::App* app) {
        o_width = app->add_option("--width", width, "image width in pixels")->check(CLI::Range(1, 16384));
        o_height = app->add_option("--height", height, "image height in pixels")->check(CLI::Range(1, 16384));
        o_shading = app->add_option("--shading", shading, "shading frequency")
                        ->check(CLI::IsMember(names(shade::kShadingNames)));
        o_spp = app->add_option("--spp", spp, "samples per pixel: 1..256, path 1..1048576 (1 = pixel centre)")
                    ->check(CLI::Range(1, shade::max_spp(shade::Renderer::path)));
        o_threads = app->add_option("--threads", threads, "worker threads (0 = all)")->check(CLI::Range(0, 1024));
        o_exposure =
            app->add_option("--exposure", exposure, "exposure in EV (radiance x 2^EV)")->check(CLI::Range(-64.0, 64.0));
        o_tonemap =
            app->add_option("--tonemap", tonemap, "tone curve")->check(CLI::IsMember(names(shade::kToneMapNames)));
        o_white = app->add_option("--white", white, "Reinhard white point (exposed radiance shown as white)")
                      ->check(CLI::Range(1e-6, 1e30));
        o_lighting = app->add_option("--lighting", lighting, "lighting equation")
                         ->check(CLI::IsMember(names(shade::kLightingNames)));
        o_cull = app->add_option("--cull", cull, "face culling")->check(CLI::IsMember(names(shade::kCullNames)));
        o_two_sided = app->add_option("--two-sided", two_sided, "light back faces with the flipped normal")
                          ->check(CLI::IsMember({"on", "off"}));
        o_renderer = app->add_option("--renderer", renderer, "rasterizer, Whitted ray tracer or path tracer")
                         ->check(CLI::IsMember(names(shade::kRendererNames)));
        o_depth = app->add_option("--max-depth", max_depth, "ray tracers: bounces after the primary hit (5, path 16)")
                      ->check(CLI::Range(0, 1024));
        o_time = app->add_option("--time", time_limit, "path: stop after the pass that passes SECONDS of sampling")
                     ->check(kFiniteNonNegative);
        o_path_sampling = app->add_option("--path-sampling", path_sampling, "path: estimators for emitters")
                              ->check(CLI::IsMember(names(shade::kPathSamplingNames)));
        o_no_rr = app->add_flag("--no-russian-roulette", no_russian_roulette, "path: trace every path to --max-depth");
        o_aperture = app->add_option("--aperture", aperture, "camera lens diameter (0 = pinhole; ray tracers)")
                         ->check(kFiniteNonNegative);
        o_focus = app->add_option("--focus-distance", focus_distance, "camera focus distance (0 = to look_at)")
                      ->check(kFiniteNonNegative);
        o_light_samples = app->add_option("--light-samples", light_samples, "ray tracer: samples per spherical light")
                              ->check(CLI::Range(1, 4096));
        o_seed = app->add_option("--seed", seed, "ray tracer: random seed");
        o_dither = app->add_option("--dither", dither, "dither when quantising to 8/16 bits")
                       ->check(CLI::IsMember({"on", "off"}));
        o_model =
            app->add_option("--model", model, "give every material this reflection model (mapped, docs/theory.md#pbr)")
                ->check(CLI::IsMember(names(shade::kReflectionModelNames)));
        app->add_option("--set", sets,
                        "change a scene field before loading: PATH=VALUE (e.g. materials.red.shininess=64)");
        app->add_flag("--allow-outside-paths", allow_outside_paths,
                      "let model files refer to files outside their folder");
    }

    std::vector<shade::SceneOverride> overrides() const { return parse_assignments(sets, "--set"); }

    static std::vector<shade::SceneOverride> parse_assignments(const std::vector<std::string>& list, const char* flag) {
        std::vector<shade::SceneOverride> out;
        for (const std::string& s : list) {
            const auto eq = s.find('=');
            if (eq == std::string::npos || eq == 0)
                throw CLI::ValidationError(flag, "expected PATH=VALUE, found '" + s + "'");
            out.push_back({s.substr(0, eq), s.substr(eq + 1)});
        }
        return out;
    }

    void apply(shade::RenderOptions& o) const {
        if (*o_width) o.width = width;
        if (*o_height) o.height = height;
        if (*o_shading) o.shading = enum_of<shade::ShadingFrequency>(shading, shade::kShadingNames);
        if (*o_spp) o.spp = spp;
        if (*o_threads) o.threads = threads;
        if (*o_exposure) o.sensor.exposure = exposure;
        if (*o_tonemap) shade::parse_tonemap(tonemap, o.sensor.tonemap);
        if (*o_white) o.sensor.white = white;
        if (*o_lighting) o.lighting = enum_of<shade::LightingEquation>(lighting, shade::kLightingNames);
        if (*o_cull) o.cull = enum_of<shade::CullMode>(cull, shade::kCullNames);
        if (*o_two_sided) o.two_sided = two_sided == "on";
        if (*o_renderer) o.renderer = enum_of<shade::Renderer>(renderer, shade::kRendererNames);
        if (*o_depth) o.max_depth = max_depth;
        if (*o_light_samples) o.light_samples = light_samples;
        if (*o_seed) o.seed = seed;
        if (*o_dither) o.sensor.dither = dither == "on";
        if (*o_time) o.time_limit = time_limit;
        if (*o_path_sampling) o.path_sampling = enum_of<shade::PathSampling>(path_sampling, shade::kPathSamplingNames);
        if (*o_no_rr) o.russian_roulette = false;
    }

    // --model: every material converted to one reflection model; --aperture, --focus-distance.
    void apply(shade::Scene& s) const {
        if ((*o_aperture || *o_focus) && s.camera.type != shade::Camera::Type::perspective)
            throw CLI::ValidationError(*o_aperture ? "--aperture" : "--focus-distance",
                                       "only a perspective camera has a lens");
        if (*o_aperture) s.camera.aperture = aperture;
        if (*o_focus) s.camera.focus_distance = focus_distance;
        if (!*o_model) return;
        const auto to = enum_of<shade::ReflectionModel>(model, shade::kReflectionModelNames);
        for (shade::Material& m : s.materials) m = shade::convert_model(m, to);
    }

    // Loads a scene to render and settles its options: the file's settings, then the flags, then
    // what depends on the renderer the two chose together (the depth's default, the spp limit).
    shade::Scene load(const std::string& path, shade::RenderOptions& o, shade::Warnings* warnings,
                      const std::vector<shade::SceneOverride>& extra = {}) const {
        o.allow_outside_paths = allow_outside_paths;
        o.spp = o.max_depth = kUnset;
        std::vector<shade::SceneOverride> all = overrides();
        all.insert(all.end(), extra.begin(), extra.end());
        shade::Scene scene = shade::load_scene(path, o, warnings, all);
        apply(o);
        apply(scene);
        if (o.max_depth == kUnset) o.max_depth = shade::default_max_depth(o.renderer);
        // A time limit without a sample count: as many samples as the time allows.
        const bool timed = o.renderer == shade::Renderer::path && o.time_limit > 0;
        if (o.spp == kUnset) o.spp = timed ? shade::max_spp(o.renderer) : 1;
        if (o.spp > shade::max_spp(o.renderer)) {
            const std::string name(shade::kRendererNames[static_cast<int>(o.renderer)]);
            const std::string msg = std::to_string(o.spp) + " samples per pixel is more than the " + name +
                                    " renderer takes: at most " + std::to_string(shade::max_spp(o.renderer)) +
                                    " (the path renderer takes up to " +
                                    std::to_string(shade::max_spp(shade::Renderer::path)) + ")";
            if (*o_spp) throw CLI::ValidationError("--spp", msg);
            throw shade::InputError(shade::Diagnostic{path, 0, 0, "render.spp: " + msg});
        }
        return scene;
    }
};

// Output flags of `render`.
struct OutputFlags {
    int bits = 8, jpeg_quality = 95;
    bool exr_half = false, alpha = false;
    void bind(CLI::App* app) {
        app->add_option("--bit-depth", bits, "PNG bits per channel")->check(CLI::IsMember({8, 16}));
        app->add_flag("--exr-half", exr_half, "EXR as 16-bit half floats");
        app->add_flag("--alpha", alpha, "write the coverage as alpha (PNG, EXR)");
        app->add_option("--jpeg-quality", jpeg_quality, "JPEG quality")->check(CLI::Range(1, 100));
    }
    shade::OutputOptions options() const { return {bits, exr_half, alpha, jpeg_quality}; }
};

bool known_output(const std::string& path) {
    const std::string ext = shade::lower_extension(path);
    return std::find(std::begin(shade::kImageExtensions), std::end(shade::kImageExtensions), ext) !=
           std::end(shade::kImageExtensions);
}

// The path tracer in passes (docs/cli.md#the-path-tracer): each pass adds samples to every pixel
// and is sized from the last one's time to take about kPassSeconds, so the progress bar moves,
// a time limit is met closely and Ctrl-C is answered quickly; the film does not depend on the
// split. Stops when `spp` samples are in, after the pass that passes `time_limit`, or on the
// first SIGINT. The first pass always completes, so the picture has at least one sample.
shade::Film render_progressive(const shade::Scene& scene, const shade::RenderOptions& o, Progress& progress,
                               std::string& work, shade::Film* variance) {
    using Clock = std::chrono::steady_clock;
    constexpr double kPassSeconds = 0.35;
    constexpr int kMaxGrowth = 8; // a pass takes at most this many times the last one's samples
    shade::PathTracer tracer(scene, o);
    const auto start = Clock::now(); // sampling time: the BVH build is not counted
    const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    const int total = o.spp;
    int pass = 1;              // samples per pixel of the next pass
    double sample_seconds = 0; // one sample per pixel, as the last pass measured it
    double rays_per_second = 0;
    bool interrupted = false, timed_out = false;
    const auto fraction = [&](double samples) {
        const double f = samples / total;
        return static_cast<float>(o.time_limit > 0 ? std::max(f, elapsed() / o.time_limit) : f);
    };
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
    const double seconds = std::max(elapsed(), 1e-9);
    char buf[200];
    std::snprintf(buf, sizeof buf, "path tracer, depth %d, %s%d spp%s, %.3g rays (%.3g rays/s)", o.max_depth,
                  interrupted ? "interrupted after " : "", tracer.samples(), timed_out ? " (time limit reached)" : "",
                  static_cast<double>(tracer.rays()), static_cast<double>(tracer.rays()) / seconds);
    work = buf;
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
                            std::string& work, shade::Film* variance) {
    using Clock = std::chrono::steady_clock;
    namespace app = shade::app;
    constexpr int B = shade::PathTracer::kBlockSamples;
    shade::PathTracer tracer(scene, o);
    const auto start = Clock::now();
    const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    const int rank = app::cluster_rank(), ranks = app::cluster_size();
    const int total = o.spp, blocks = (total + B - 1) / B;
    const auto block_samples = [&](int k) { return std::min(B, total - k * B); };
    bool interrupted = false, timed_out = false;
    shade::BlockSums mine, theirs;
    const auto fraction = [&] {
        const double f = static_cast<double>(tracer.samples()) / total;
        return static_cast<float>(o.time_limit > 0 ? std::max(f, elapsed() / o.time_limit) : f);
    };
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
            progress(fraction(), buf);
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
    const double seconds = std::max(elapsed(), 1e-9);
    char buf[220];
    std::snprintf(buf, sizeof buf, "path tracer, depth %d, %s%d spp%s, %.3g rays (%.3g rays/s), %d ranks", o.max_depth,
                  interrupted ? "interrupted after " : "", tracer.samples(), timed_out ? " (time limit reached)" : "",
                  static_cast<double>(tracer.rays()), static_cast<double>(tracer.rays()) / seconds, ranks);
    work = buf;
    if (variance) *variance = tracer.variance();
    return tracer.film();
}

// Render with the chosen renderer; `work` describes what was done and how many samples, for the
// summary. `variance` (path tracer only) receives the variance of the mean per pixel.
// With `job`, the path tracer splits its samples over the ranks of an MPI job.
shade::Film render_film(const shade::Scene& scene, const shade::RenderOptions& o, Progress& progress, std::string& work,
                        shade::Film* variance = nullptr, bool job = false) {
    const auto t0 = std::chrono::steady_clock::now();
    const shade::ProgressFn report = [&](float f) { progress(f); };
    if (o.renderer == shade::Renderer::path)
        return job && shade::app::cluster_distributed() ? render_path_job(scene, o, progress, work, variance)
                                                        : render_progressive(scene, o, progress, work, variance);
    if (o.renderer == shade::Renderer::trace) {
        shade::TraceStats stats;
        shade::Film f = shade::render_trace(scene, o, report, &stats);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        char buf[160];
        std::snprintf(buf, sizeof buf, "ray tracer, depth %d, %.3g rays (%.3g rays/s), %d spp", o.max_depth,
                      static_cast<double>(stats.rays), static_cast<double>(stats.rays) / s, o.spp);
        work = buf;
        return f;
    }
    work =
        std::string(shade::kShadingNames[static_cast<int>(o.shading)]) + " shading, " + std::to_string(o.spp) + " spp";
    return shade::render_raster(scene, o, report);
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

// An AOV film made displayable: radiance views go through the sensor; value views are stored
// as their values (normals as (n + 1) / 2, depth from near = black to far = white).
shade::Film displayable_aov(const shade::AovImage& a) {
    shade::Film f = a.film;
    if (a.radiance) return f;
    const auto alpha = [&](std::size_t i) { return f.alpha.empty() ? 1.0f : f.alpha[i]; }; // empty: opaque
    float lo = INFINITY, hi = -INFINITY;
    if (a.name == "depth")
        for (std::size_t i = 0; i < f.pixels.size(); ++i)
            if (alpha(i) > 0) lo = std::min(lo, f.pixels[i].x / alpha(i)), hi = std::max(hi, f.pixels[i].x / alpha(i));
    for (std::size_t i = 0; i < f.pixels.size(); ++i) {
        shade::Rgb v = alpha(i) > 0 ? f.pixels[i] / alpha(i) : shade::Rgb{0, 0, 0};
        if (a.name == "normal") v = (v + shade::Rgb{1, 1, 1}) * 0.5f;
        if (a.name == "depth") v = shade::Rgb{1, 1, 1} * (hi > lo ? (v.x - lo) / (hi - lo) : 0.0f);
        if (alpha(i) == 0) v = {0, 0, 0};
        f.pixels[i] = {shade::srgb_decode(v.x), shade::srgb_decode(v.y), shade::srgb_decode(v.z)}; // stored as is
    }
    f.alpha.clear();
    return f;
}

// The debug views of the first hit (render_aovs), and with the path tracer the variance of its
// mean per pixel ("variance", from a full render: samples, time limit and Ctrl-C as for the picture).
int write_aovs(const shade::Scene& scene, const shade::RenderOptions& o, const std::vector<std::string>& list,
               const std::string& out_path, const shade::OutputOptions& output, bool quiet) {
    const bool path = o.renderer == shade::Renderer::path;
    std::vector<shade::Aov> aovs;
    bool with_variance = false;
    for (const std::string& n : list) {
        if (n == "all") {
            for (std::size_t i = 0; i < std::size(shade::kAovNames); ++i) aovs.push_back(static_cast<shade::Aov>(i));
            with_variance |= path;
        } else if (n == kVarianceAov) {
            if (!path) throw CLI::ValidationError("--aov", "'variance' is the path tracer's: add --renderer path");
            with_variance = true;
        } else {
            aovs.push_back(static_cast<shade::Aov>(shade::find_name(n, shade::kAovNames)));
        }
    }
    std::vector<shade::AovImage> images;
    if (!aovs.empty()) images = shade::render_aovs(scene, o, aovs);
    if (with_variance) {
        Progress progress(!quiet && ::isatty(2));
        std::string work;
        shade::AovImage v{std::string(kVarianceAov), {}, false};
        render_film(scene, o, progress, work, &v.film);
        progress.finish();
        v.film.alpha.clear(); // a value per pixel, covered or not
        images.push_back(std::move(v));
        if (!quiet) std::printf("variance of the mean: %s\n", work.c_str());
    }
    const std::filesystem::path out(out_path);
    if (shade::is_hdr_extension(out) && out.extension() == ".exr") {
        std::vector<std::pair<std::string, const shade::Film*>> layers;
        for (const auto& a : images) layers.push_back({a.name, &a.film});
        shade::write_exr_layers(layers, out);
        if (!quiet) std::printf("%zu debug views -> %s (EXR layers)\n", images.size(), out_path.c_str());
        return kExitOk;
    }
    for (const auto& a : images) {
        const std::filesystem::path p =
            out.parent_path() / (out.stem().string() + "." + a.name + out.extension().string());
        shade::SensorSettings sensor = o.sensor;
        if (!a.radiance) sensor = {0, shade::ToneMap::clamp, INFINITY, false};
        shade::write_image(shade::is_hdr_extension(out) ? a.film : displayable_aov(a), p, sensor, output);
        if (!quiet) std::printf("%s -> %s\n", a.name.c_str(), p.string().c_str());
    }
    return kExitOk;
}

std::string describe(const shade::Light& l) {
    char buf[256];
    std::visit(
        Overload{
            [&](const shade::DirectionalLight& d) {
                std::snprintf(buf, sizeof buf, "directional  direction (%g, %g, %g)", d.direction.x, d.direction.y,
                              d.direction.z);
            },
            [&](const shade::PointLight& p) {
                std::snprintf(buf, sizeof buf,
                              "point        position (%g, %g, %g), attenuation [%g, %g, %g], radius %g", p.position.x,
                              p.position.y, p.position.z, p.attenuation.constant, p.attenuation.linear,
                              p.attenuation.quadratic, p.radius);
            },
            [&](const shade::SpotLight& s) {
                std::snprintf(
                    buf, sizeof buf,
                    "spot         position (%g, %g, %g), direction (%g, %g, %g), cutoff %g deg, exponent %g, radius %g",
                    s.position.x, s.position.y, s.position.z, s.direction.x, s.direction.y, s.direction.z,
                    shade::degrees(s.cutoff), s.exponent, s.radius);
            },
        },
        l);
    return buf;
}

int run_info(const std::string& path, const std::vector<shade::SceneOverride>& overrides) {
    shade::RenderOptions options;
    shade::Warnings warnings;
    const shade::Scene scene = shade::load_scene(path, options, &warnings, overrides);
    const shade::Bounds3 b = scene.bounds();
    std::printf("scene      %s\n", path.c_str());
    std::printf("image      %d x %d, renderer %s, shading %s, lighting %s, %d spp\n", options.width, options.height,
                std::string(shade::kRendererNames[static_cast<int>(options.renderer)]).c_str(),
                std::string(shade::kShadingNames[static_cast<int>(options.shading)]).c_str(),
                std::string(shade::kLightingNames[static_cast<int>(options.lighting)]).c_str(), options.spp);
    std::printf("camera     %s at (%g, %g, %g) looking at (%g, %g, %g)\n",
                scene.camera.type == shade::Camera::Type::perspective ? "perspective" : "orthographic",
                scene.camera.position.x, scene.camera.position.y, scene.camera.position.z, scene.camera.look_at.x,
                scene.camera.look_at.y, scene.camera.look_at.z);
    std::printf("objects    %zu (%zu meshes), %zu triangles\n", scene.objects.size(), scene.meshes.size(),
                scene.triangle_count());
    if (!b.empty())
        std::printf("bounds     (%g, %g, %g) - (%g, %g, %g)\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
    std::printf("ambient    (%g, %g, %g)\n", scene.ambient.x, scene.ambient.y, scene.ambient.z);
    if (scene.environment.image)
        std::printf("environment %d x %d image, intensity %g\n", scene.environment.image->width,
                    scene.environment.image->height, scene.environment.intensity);
    else if (shade::has_environment(scene.environment))
        std::printf("environment uniform (%g, %g, %g)\n", scene.environment.color.x, scene.environment.color.y,
                    scene.environment.color.z);
    std::printf("lights     %zu\n", scene.lights.size());
    for (const auto& l : scene.lights) std::printf("  %s\n", describe(l).c_str());
    std::printf("materials  %zu\n", scene.materials.size());
    static constexpr const char* kFresnel[] = {"none", "schlick", "dielectric", "conductor", "conductor-approx"};
    for (const auto& m : scene.materials) {
        if (m.model == shade::ReflectionModel::pbr)
            std::printf("  %-12s pbr, base (%g, %g, %g), metallic %g, roughness %g, emission (%g, %g, %g)\n",
                        m.name.c_str(), m.base_color.x, m.base_color.y, m.base_color.z, m.metallic, m.roughness,
                        m.emission.x, m.emission.y, m.emission.z);
        else
            std::printf("  %-12s %s, diffuse (%g, %g, %g), specular (%g, %g, %g), shininess %g, fresnel %s\n",
                        m.name.c_str(), std::string(shade::kReflectionModelNames[static_cast<int>(m.model)]).c_str(),
                        m.diffuse.x, m.diffuse.y, m.diffuse.z, m.specular.x, m.specular.y, m.specular.z, m.shininess,
                        kFresnel[static_cast<int>(m.fresnel)]);
    }
    if (scene.lights.empty() && scene.ambient == shade::Rgb{0, 0, 0} && !shade::has_environment(scene.environment))
        warnings.push_back({path, 0, 0, "no lights, no ambient and no environment: only emission will show"});
    std::printf("problems   %zu\n", warnings.size());
    for (const auto& w : warnings) std::printf("  %s\n", w.to_string().c_str());
    return kExitOk;
}

// Splits "a,b,[1,2,3]" at the commas outside brackets.
std::vector<std::string> split_values(const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    int depth = 0;
    for (char c : s) {
        if (c == '[' || c == '{') ++depth;
        if (c == ']' || c == '}') --depth;
        if (c == ',' && depth == 0) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

int run_grid(const std::string& scene_path, const std::vector<std::string>& vary, const RenderFlags& flags,
             const std::string& out_path, bool quiet) {
    struct Axis {
        std::string path, label;
        std::vector<std::string> values;
    };
    std::vector<Axis> axes;
    for (const shade::SceneOverride& o : RenderFlags::parse_assignments(vary, "--vary")) {
        const std::string label = o.path.substr(o.path.rfind('.') + 1);
        axes.push_back({o.path, label, split_values(o.value)});
        for (const auto& v : axes.back().values)
            if (v.empty()) throw CLI::ValidationError("--vary", "empty value in '" + o.path + "=" + o.value + "'");
    }
    std::size_t count = 1;
    for (const Axis& a : axes) count *= a.values.size();
    if (count > 400) throw CLI::ValidationError("--vary", std::to_string(count) + " combinations; at most 400");
    const shade::app::Font font(shade::app::default_font_path());
    // Under MPI, cell i is rendered by rank i mod R and sent to rank 0, which lays out the sheet.
    namespace app = shade::app;
    const int rank = app::cluster_rank(), ranks = app::cluster_size();
    std::vector<shade::app::SheetCell> cells(count);
    std::vector<char> dither(count, 0);
    const auto t0 = std::chrono::steady_clock::now();
    on_every_rank([&] {
        for (std::size_t i = 0; i < count; ++i) {
            std::vector<shade::SceneOverride> overrides;
            std::string label;
            std::size_t rest = i;
            for (const Axis& a : axes) { // the first axis varies fastest: it runs along the columns
                const std::string& v = a.values[rest % a.values.size()];
                rest /= a.values.size();
                overrides.push_back({a.path, v});
                label += (label.empty() ? "" : "  ") + a.label + "=" + v;
            }
            cells[i].label = label;
            if (static_cast<int>(i % static_cast<std::size_t>(ranks)) != rank) continue;
            shade::RenderOptions o;
            const shade::Scene scene = flags.load(scene_path, o, nullptr, overrides);
            std::string work;
            Progress silent(false);
            shade::Film film = render_film(scene, o, silent, work);
            film.alpha.clear();
            cells[i].image = shade::develop(film, o.sensor);
            dither[i] = o.sensor.dither ? 1 : 0;
            if (!quiet) std::fprintf(stderr, "\r%zu/%zu", i + 1, count);
        }
    });
    for (std::size_t i = 0; i < count; ++i) { // the cells of the other ranks, in order
        const int owner = static_cast<int>(i % static_cast<std::size_t>(ranks));
        if (owner == 0) continue;
        shade::DisplayImage& d = cells[i].image;
        if (rank == owner) {
            const int head[4] = {d.width, d.height, d.has_alpha ? 1 : 0, dither[i]};
            app::cluster_send(0, head, sizeof head);
            app::cluster_send(0, d.values.data(), d.values.size() * sizeof(float));
        } else if (rank == 0) {
            int head[4];
            app::cluster_recv(owner, head, sizeof head);
            d.width = head[0], d.height = head[1], d.has_alpha = head[2] != 0, dither[i] = static_cast<char>(head[3]);
            d.values.resize(static_cast<std::size_t>(d.width) * d.height * d.channels());
            app::cluster_recv(owner, d.values.data(), d.values.size() * sizeof(float));
        }
    }
    if (rank != 0) return kExitOk;
    shade::SensorSettings sensor;
    sensor.dither = count > 0 && dither[count - 1] != 0; // as the last cell's options say
    if (!quiet) std::fprintf(stderr, "\r%*s\r", 20, "");
    std::string title = std::filesystem::path(scene_path).filename().string() + ":";
    for (const Axis& a : axes) title += " " + a.path;
    const shade::DisplayImage sheet =
        shade::app::contact_sheet(cells, static_cast<int>(axes.empty() ? 1 : axes[0].values.size()), title, font);
    shade::write_display_image(sheet, out_path, {}, sensor.dither);
    if (!quiet)
        std::printf("%s: %zu renders in %.2f s -> %s (%dx%d)\n", scene_path.c_str(), count,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), out_path.c_str(),
                    sheet.width, sheet.height);
    return kExitOk;
}

int run_compare(const std::string& a_path, const std::string& b_path, const std::string& diff_path,
                const std::string& metric, double threshold, bool has_threshold, const shade::SensorSettings& sensor) {
    shade::Film a = shade::read_image(a_path), b = shade::read_image(b_path);
    const bool hdr = shade::is_hdr_extension(a_path) && shade::is_hdr_extension(b_path);
    // Mixed HDR and display images are compared as display values: the HDR one through the sensor.
    auto to_display = [&](shade::Film& f, const std::string& path) {
        if (hdr || !shade::is_hdr_extension(path)) return;
        const shade::DisplayImage d = shade::develop(f, sensor);
        for (std::size_t i = 0; i < f.pixels.size(); ++i)
            f.pixels[i] = {d.values[3 * i], d.values[3 * i + 1], d.values[3 * i + 2]};
    };
    to_display(a, a_path);
    to_display(b, b_path);
    float peak = 1;
    if (hdr) {
        peak = 0;
        for (const shade::Rgb& c : a.pixels) peak = std::max(peak, shade::max_component(c));
        if (!(peak > 0)) peak = 1;
    }
    shade::ImageDifference d;
    try {
        d = shade::compare_images(a, b, peak);
    } catch (const std::invalid_argument& e) {
        std::cerr << "shade: error: " << a_path << " vs " << b_path << ": " << e.what() << "\n";
        return kExitFailure;
    }
    std::printf("compare    %s vs %s (%dx%d, %s values, peak %g)\n", a_path.c_str(), b_path.c_str(), a.width, a.height,
                hdr ? "linear" : "display", peak);
    std::printf("RMSE       %.6g\nPSNR       %.4g dB\nSSIM       %.6f\nmax error  %.6g\n", d.rmse, d.psnr, d.ssim,
                d.max_error);
    if (!diff_path.empty()) {
        const shade::Film heat = shade::difference_heatmap(a, b, static_cast<float>(d.max_error > 0 ? d.max_error : 1));
        shade::write_image(heat, diff_path, {0, shade::ToneMap::clamp, INFINITY, false});
        std::printf("diff       %s (black = 0, white = %g)\n", diff_path.c_str(), d.max_error);
    }
    if (!has_threshold) return kExitOk;
    const double value = metric == "psnr" ? d.psnr : metric == "ssim" ? d.ssim : metric == "max" ? d.max_error : d.rmse;
    const bool fails = (metric == "psnr" || metric == "ssim") ? value < threshold : value > threshold;
    std::printf("threshold  %s %s %g: %s\n", metric.c_str(),
                (metric == "psnr" || metric == "ssim") ? ">=" : "<=", threshold, fails ? "FAILED" : "passed");
    return fails ? kExitDifferent : kExitOk;
}

// `shade view ARGS...` runs the viewer, the shade-view binary beside this one (docs/viewer.md),
// with the same arguments, as git runs its subcommands. Returns only when it cannot.
int exec_viewer(int argc, char** argv) {
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::filesystem::path viewer = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "shade-view";
    if (!std::filesystem::exists(viewer)) {
        std::cerr << "shade: error: the viewer is not built: install libglfw3-dev and libimgui-dev "
                     "(scripts/install-deps.sh) and rebuild\n";
        return kExitFailure;
    }
    std::vector<char*> args{const_cast<char*>(viewer.c_str())};
    for (int i = 2; i <= argc; ++i) args.push_back(argv[i]); // argv[argc] is the closing null
    ::execv(viewer.c_str(), args.data());
    std::cerr << "shade: error: " << viewer.string() << ": " << std::strerror(errno) << "\n";
    return kExitFailure;
}

} // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && std::strcmp(argv[1], "view") == 0) return exec_viewer(argc, argv);
    CLI::App app{"shade: the shading algorithms of computer graphics, faithfully, measurably and fast"};
    app.set_version_flag("--version", std::string("shade ") + SHADE_VERSION);
    app.require_subcommand(1);

    // render
    std::string scene_path, out_path;
    std::vector<std::string> aov;
    bool quiet = false;
    RenderFlags render_flags;
    OutputFlags output_flags;
    auto* render = app.add_subcommand("render", "render a scene (.json) or a model (.obj) to an image");
    render->add_option("scene", scene_path, "scene file")->required();
    render->add_option("-o,--output", out_path, "output image: .png, .jpg (sRGB), .exr, .hdr, .pfm (linear)");
    render_flags.bind(render);
    output_flags.bind(render);
    std::vector<std::string> aov_names = names(shade::kAovNames);
    aov_names.push_back(std::string(kVarianceAov));
    aov_names.push_back("all");
    render->add_option("--aov", aov, "debug views instead of the picture: " + CLI::detail::join(aov_names, ","))
        ->delimiter(',')
        ->check(CLI::IsMember(aov_names));
    render->add_flag("-q,--quiet", quiet, "no progress bar and no summary");

    // info
    auto* info = app.add_subcommand("info", "describe a scene: triangles, lights, materials, bounds, problems");
    std::string info_path;
    std::vector<std::string> info_sets;
    info->add_option("scene", info_path, "scene file")->required();
    info->add_option("--set", info_sets, "change a scene field before loading: PATH=VALUE");

    // compare
    auto* compare = app.add_subcommand("compare", "compare two images: RMSE, PSNR, SSIM, maximum error");
    std::string cmp_a, cmp_b, diff_path, metric = "rmse", cmp_tonemap;
    double threshold = 0;
    float cmp_exposure = 0;
    compare->add_option("reference", cmp_a, "reference image")->required();
    compare->add_option("test", cmp_b, "image to compare")->required();
    compare->add_option("--diff", diff_path, "write a heat map of the difference");
    auto* o_threshold = compare->add_option("--threshold", threshold, "exit 3 when the metric is worse than this");
    compare->add_option("--metric", metric, "metric of --threshold")
        ->check(CLI::IsMember({"rmse", "psnr", "ssim", "max"}));
    compare->add_option("--exposure", cmp_exposure, "sensor for an HDR image compared with a display image");
    compare->add_option("--tonemap", cmp_tonemap, "tone curve for that")
        ->check(CLI::IsMember(names(shade::kToneMapNames)));

    // grid
    auto* grid =
        app.add_subcommand("grid", "render every combination of varied scene fields as one labelled contact sheet");
    std::string grid_scene, grid_out = "grid.png";
    std::vector<std::string> vary;
    RenderFlags grid_flags;
    grid->add_option("scene", grid_scene, "scene file")->required();
    grid->add_option("--vary", vary, "PATH=V1,V2,... (repeatable; the first runs along the columns)")->required();
    grid->add_option("-o,--output", grid_out, "contact sheet (.png or .jpg)");
    grid_flags.bind(grid);
    grid->add_flag("-q,--quiet", quiet, "no progress and no summary");

    // plot
    auto* plot = app.add_subcommand("plot", "draw a plot of the shading core as SVG");
    std::string plot_kind, plot_out;
    float plot_cutoff = 30;
    std::vector<float> plot_exponents{1, 5, 20, 100};
    plot->add_option("kind", plot_kind, "fresnel | spot")->required()->check(CLI::IsMember({"fresnel", "spot"}));
    plot->add_option("-o,--output", plot_out, "SVG file (default: <kind>.svg)");
    plot->add_option("--cutoff", plot_cutoff, "spot: cut-off in degrees")->check(CLI::Range(0.0, 90.0));
    plot->add_option("--exponents", plot_exponents, "spot: exponents")->delimiter(',')->check(CLI::Range(0.0, 1e6));

    app.add_subcommand("view", "open an interactive window on a scene (docs/viewer.md; `shade view --help`)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {
        return app.exit(e) == 0 ? kExitOk : kExitUsage;
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return kExitUsage;
    }

    // Under mpirun or srun with more than one rank, `render` and `grid` split their work over
    // the ranks (docs/distributed.md); rank 0 prints and writes, the others print only errors.
    struct LeaveJob {
        ~LeaveJob() { shade::app::cluster_finalize(); }
    } leave_job;
    if (*render || *grid) shade::app::cluster_init(argc, argv);
    const int rank = shade::app::cluster_rank();
    if (rank != 0) quiet = true;

    try {
        if (*info) return run_info(info_path, RenderFlags::parse_assignments(info_sets, "--set"));
        if (*compare) {
            shade::SensorSettings sensor{cmp_exposure, shade::ToneMap::clamp, INFINITY, false};
            if (!cmp_tonemap.empty()) shade::parse_tonemap(cmp_tonemap, sensor.tonemap);
            return run_compare(cmp_a, cmp_b, diff_path, metric, threshold, o_threshold->count() > 0, sensor);
        }
        if (*grid) {
            const std::string ext = std::filesystem::path(grid_out).extension().string();
            if (ext != ".png" && ext != ".jpg" && ext != ".jpeg") {
                if (rank == 0)
                    std::cerr << "shade: error: " << grid_out << ": a contact sheet is written as .png or .jpg\n";
                return kExitUsage;
            }
            return run_grid(grid_scene, vary, grid_flags, grid_out, quiet);
        }
        if (*plot) {
            if (plot_out.empty()) plot_out = plot_kind + ".svg";
            const std::string svg = plot_kind == "fresnel" ? shade::app::fresnel_plot_svg()
                                                           : shade::app::spot_plot_svg(plot_cutoff, plot_exponents);
            const std::string tmp = plot_out + ".tmp";
            std::ofstream(tmp) << svg;
            std::filesystem::rename(tmp, plot_out);
            std::printf("%s plot -> %s\n", plot_kind.c_str(), plot_out.c_str());
            return kExitOk;
        }

        shade::RenderOptions options;
        shade::Warnings warnings;
        shade::Scene scene;
        on_every_rank([&] { scene = render_flags.load(scene_path, options, &warnings); });
        if (rank == 0) print_diagnostics(warnings, "warning");
        if (out_path.empty()) out_path = std::filesystem::path(scene_path).stem().string() + ".png";
        if (!known_output(out_path)) {
            if (rank == 0)
                std::cerr << "shade: error: " << out_path << ": unknown output format '"
                          << std::filesystem::path(out_path).extension().string()
                          << "' (expected .png, .jpg, .exr, .hdr or .pfm)\n";
            return kExitUsage;
        }
        if (options.renderer == shade::Renderer::path) {
            if (!quiet)
                for (const std::string& note : shade::path_notes(scene)) std::cerr << "shade: note: " << note << "\n";
            std::signal(SIGINT, on_sigint); // Ctrl-C: stop after the passes done, write the picture
        }
        // Debug views take no part in a job: rank 0 renders them while the others wait. The path
        // tracer deals sample blocks; the rasterizer and the Whitted tracer deal image tiles
        // (docs/distributed.md).
        if (!aov.empty()) {
            int code = kExitOk;
            on_every_rank([&] {
                if (rank == 0) code = write_aovs(scene, options, aov, out_path, output_flags.options(), quiet);
            });
            return code;
        }

        Progress progress(!quiet && ::isatty(2));
        const auto t0 = std::chrono::steady_clock::now();
        std::string work;
        shade::Film film;
        const bool tiles = shade::app::cluster_distributed() && options.renderer != shade::Renderer::path;
        on_every_rank([&] {
            shade::RenderOptions part = options;
            if (tiles) part.tile_stride = shade::app::cluster_size(), part.tile_offset = rank;
            film = render_film(scene, part, progress, work, nullptr, true);
        });
        if (tiles) gather_tiles(film);
        if (rank != 0) return kExitOk;
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress.finish();
        shade::write_image(film, out_path, options.sensor, output_flags.options());
        if (!quiet)
            std::printf("%s: %dx%d, %zu triangles, %zu lights, %s, %.3f s -> %s\n", scene_path.c_str(), options.width,
                        options.height, scene.triangle_count(), scene.lights.size(), work.c_str(), seconds,
                        out_path.c_str());
        return kExitOk;
    } catch (const JobFailure& e) { // every rank failed together: rank 0 speaks for the job
        if (rank == 0) std::cerr << e.message;
        return e.code;
    } catch (const CLI::ValidationError& e) {
        std::cerr << "shade: error: " << e.what() << "\n";
        return kExitUsage;
    } catch (const shade::InputError& e) {
        print_diagnostics(e.diagnostics(), "error");
        return kExitFailure;
    } catch (const shade::IoError& e) {
        std::cerr << "shade: error: " << e.what() << "\n";
        return kExitFailure;
    } catch (const std::bad_alloc&) {
        std::cerr << "shade: error: out of memory\n";
        return kExitFailure;
    } catch (const std::exception& e) {
        std::cerr << "shade: error: " << e.what() << "\n";
        return kExitFailure;
    }
}
