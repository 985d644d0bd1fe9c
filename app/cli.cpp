// The shared pieces of the command line declared in cli.h: error reporting, the progress bar,
// the SIGINT flag and the flags bound to RenderOptions.
#include "cli.h"

#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>

#include <unistd.h>

#include "distributed.h"
#include "shade/path.h"

namespace shade::app {

CLI::Validator number(double lo, double hi, bool integer) {
    std::string range = exact(lo) + ".." + exact(hi);
    return CLI::Validator(
        [=](std::string& s) -> std::string {
            const std::string q = "'" + shade::printable(s) + "'";
            const char* b = s.data();
            const char* e = b + s.size();
            if (b != e && *b == '+') ++b; // from_chars takes no '+'
            double d = 0;
            const auto r = std::from_chars(b, e, d);
            if (r.ptr != e || b == e) return q + " is not a number";
            if (r.ec == std::errc::result_out_of_range) return q + " is out of range: expected " + range;
            if (!std::isfinite(d)) return q + " is not a finite number";
            if (integer && d != std::floor(d)) return q + " is not a whole number";
            if (d < lo || d > hi) return q + " is out of range: expected " + range;
            return {};
        },
        (integer ? "INT in " : "NUMBER in ") + range);
}

CLI::Validator one_of(std::vector<std::string> choices) {
    const std::string list = CLI::detail::join(choices, ", ");
    return CLI::Validator(
        [=](std::string& s) -> std::string {
            if (std::find(choices.begin(), choices.end(), s) != choices.end()) return {};
            const std::vector<std::string_view> views(choices.begin(), choices.end());
            return "'" + shade::printable(s) + "' is not one of " + list + shade::did_you_mean(s, views);
        },
        "{" + CLI::detail::join(choices, ",") + "}");
}

const CLI::Validator kFiniteNonNegative = number(0, std::numeric_limits<double>::max());

void say(const char* level, const std::string& text) {
    std::string line = "shade: ";
    line += level;
    line += ": ";
    line += shade::printable(text);
    line += "\n";
    std::fputs(line.c_str(), stderr);
}

std::string usage_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
    // The subcommand is the first argument (no global flags but --help and --version).
    const CLI::App* sub = nullptr;
    std::vector<std::string> sub_names;
    for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) {
        sub_names.push_back(s->get_name());
        if (argc > 1 && s->get_name() == argv[1]) sub = s;
    }
    const std::vector<std::string_view> sub_views(sub_names.begin(), sub_names.end());
    if (!sub) {
        if (argc > 1 && argv[1][0] != '-')
            return "unknown subcommand '" + std::string(argv[1]) + "'" + shade::did_you_mean(argv[1], sub_views) +
                   " (the subcommands: " + CLI::detail::join(sub_names, ", ") + ")";
        if (argc > 1)
            return "unknown flag '" + std::string(argv[1]) + "' (before the subcommand only --help and --version)";
        return "a subcommand is required: " + CLI::detail::join(sub_names, ", ") + " (see shade --help)";
    }
    const std::string prefix = sub->get_name() + ": ";
    std::vector<std::string> flags;
    for (const CLI::Option* o : sub->get_options()) {
        for (const std::string& n : o->get_lnames()) flags.push_back("--" + n);
        for (const std::string& n : o->get_snames()) flags.push_back("-" + n);
    }
    const std::vector<std::string_view> flag_views(flags.begin(), flags.end());
    if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
        for (int i = 2; i < argc; ++i) {
            std::string a = argv[i];
            if (a.size() < 2 || a[0] != '-' || a == "--") continue;
            double ignored = 0;
            if (std::from_chars(a.data(), a.data() + a.size(), ignored).ptr == a.data() + a.size()) continue; // -1
            if (const auto eq = a.find('='); eq != std::string::npos) a.resize(eq);
            if (std::find(flags.begin(), flags.end(), a) != flags.end()) continue;
            return prefix + "unknown flag '" + a + "'" + shade::did_you_mean(a, flag_views) + " (see shade " +
                   sub->get_name() + " --help)";
        }
        std::string extras;
        for (const std::string& x : sub->remaining()) extras += (extras.empty() ? "'" : " '") + x + "'";
        return prefix + "unexpected argument " + (extras.empty() ? std::string(e.what()) : extras);
    }
    if (dynamic_cast<const CLI::ConversionError*>(&e)) {
        // "Could not convert: --seed = abc"
        const std::string w = e.what();
        const auto colon = w.find(": "), eq = w.find(" = ");
        if (colon != std::string::npos && eq != std::string::npos && eq > colon)
            return prefix + w.substr(colon + 2, eq - colon - 2) + ": '" + w.substr(eq + 3) + "' is not a number";
    }
    return prefix + e.what();
}

void print_diagnostics(const std::vector<shade::Diagnostic>& ds, const char* level) {
    for (const auto& d : ds) say(level, d.to_string());
}

// The exit code and message of a failure, as main() reports it (`message` ends with a newline).
int describe_error(std::exception_ptr e, std::string& message) {
    try {
        std::rethrow_exception(e);
    } catch (const CLI::ValidationError& x) {
        message = "shade: error: " + shade::printable(x.what()) + "\n";
        return kExitUsage;
    } catch (const UsageError& x) {
        message = "shade: error: " + shade::printable(x.what()) + "\n";
        return kExitUsage;
    } catch (const shade::InputError& x) {
        message.clear();
        for (const auto& d : x.diagnostics()) message += "shade: error: " + shade::printable(d.to_string()) + "\n";
        return kExitFailure;
    } catch (const std::bad_alloc&) {
        message = "shade: error: out of memory\n";
        return kExitFailure;
    } catch (const std::exception& x) {
        message = "shade: error: " + shade::printable(x.what()) + "\n";
        return kExitFailure;
    }
}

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

void Progress::operator()(float f, const std::string& detail) {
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

void Progress::finish() {
    if (m_enabled) std::fprintf(stderr, "\r%*s\r", m_columns, "");
}

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs a lock-free flag");
extern "C" void on_sigint(int) {
    g_interrupted.store(true);
    std::signal(SIGINT, on_fatal_signal);
}

void RenderFlags::bind(CLI::App* app) {
    o_width = app->add_option("--width", width, "image width in pixels")->check(number(1, 16384, true));
    o_height = app->add_option("--height", height, "image height in pixels")->check(number(1, 16384, true));
    o_shading = app->add_option("--shading", shading, "shading frequency")->check(one_of(names(shade::kShadingNames)));
    o_spp = app->add_option("--spp", spp, "samples per pixel: 1..256, path 1..1048576 (1 = pixel centre)")
                ->check(number(1, shade::max_spp(shade::Renderer::path), true));
    o_threads = app->add_option("--threads", threads, "worker threads (0 = all)")->check(number(0, 1024, true));
    o_exposure =
        app->add_option("--exposure", exposure, "exposure in EV (radiance x 2^EV)")->check(number(-64.0, 64.0));
    o_tonemap = app->add_option("--tonemap", tonemap, "tone curve")->check(one_of(names(shade::kToneMapNames)));
    o_white = app->add_option("--white", white, "Reinhard white point (exposed radiance shown as white)")
                  ->check(number(1e-6, 1e30));
    o_lighting =
        app->add_option("--lighting", lighting, "lighting equation")->check(one_of(names(shade::kLightingNames)));
    o_math = app->add_option("--math", math, "fast (documented error bounds) or exact (C library) pow")
                 ->check(one_of(names(shade::kMathNames)));
    o_cull = app->add_option("--cull", cull, "face culling")->check(one_of(names(shade::kCullNames)));
    o_two_sided = app->add_option("--two-sided", two_sided, "light back faces with the flipped normal")
                      ->check(one_of({"on", "off"}));
    o_renderer = app->add_option("--renderer", renderer, "rasterizer, Whitted ray tracer or path tracer")
                     ->check(one_of(names(shade::kRendererNames)));
    o_depth = app->add_option("--max-depth", max_depth, "ray tracers: bounces after the primary hit (5, path 16)")
                  ->check(number(0, 1024, true));
    o_time = app->add_option("--time", time_limit, "path: stop after the pass that passes SECONDS of sampling")
                 ->check(kFiniteNonNegative);
    o_path_sampling = app->add_option("--path-sampling", path_sampling, "path: estimators for emitters")
                          ->check(one_of(names(shade::kPathSamplingNames)));
    o_no_rr = app->add_flag("--no-russian-roulette", no_russian_roulette, "path: trace every path to --max-depth");
    o_fov = app->add_option("--fov", fov, "camera's vertical field of view in degrees (perspective cameras)")
                ->check(number(0.001, 179.999));
    o_env = app->add_option("--env", env, "environment image (.hdr, .exr, .pfm, ...), radiance around the scene");
    o_aperture = app->add_option("--aperture", aperture, "camera lens diameter (0 = pinhole; ray tracers)")
                     ->check(kFiniteNonNegative);
    o_focus = app->add_option("--focus-distance", focus_distance, "camera focus distance (0 = to look_at)")
                  ->check(kFiniteNonNegative);
    o_light_samples = app->add_option("--light-samples", light_samples, "ray tracer: samples per spherical light")
                          ->check(number(1, 4096, true));
    o_seed = app->add_option("--seed", seed, "ray tracer: random seed")->check(number(0, 4294967295.0, true));
    o_dither = app->add_option("--dither", dither, "dither when quantising to 8/16 bits")->check(one_of({"on", "off"}));
    o_model =
        app->add_option("--model", model, "give every material this reflection model (mapped, docs/theory.md#pbr)")
            ->check(one_of(names(shade::kReflectionModelNames)));
    app->add_option("--set", sets, "change a scene field before loading: PATH=VALUE (e.g. materials.red.shininess=64)")
        ->allow_extra_args(false); // one value per --set, so it may come before the scene
    app->add_flag("--allow-outside-paths", allow_outside_paths, "let model files refer to files outside their folder");
    app->add_flag("--ground", ground, "a model file rendered directly stands on a ground plane");
    o_up = app->add_option("--up", up, "a model file rendered directly: its up axis (z: Blender's OBJ export)")
               ->check(one_of({"y", "z"}));
    const CLI::Validator camera_number = number(1, 1e6, true);
    o_camera = app->add_option("--camera", camera,
                               "a model file rendered directly: file (its first camera), N (its N-th) or auto "
                               "(framed, ignoring its cameras)")
                   ->check(CLI::Validator(
                       [=](std::string& s) -> std::string {
                           if (s == "file" || s == "auto") return {};
                           if (std::string n = s; camera_number(n).empty()) return {};
                           return "'" + shade::printable(s) + "' is not file, auto or a camera number 1..1000000";
                       },
                       "{file,auto,N}"));
}

std::vector<shade::SceneOverride> RenderFlags::parse_assignments(const std::vector<std::string>& list,
                                                                 const char* flag) {
    std::vector<shade::SceneOverride> out;
    for (const std::string& s : list) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0)
            throw CLI::ValidationError(flag, "expected PATH=VALUE, found '" + s + "'");
        out.push_back({s.substr(0, eq), s.substr(eq + 1)});
    }
    return out;
}

void RenderFlags::apply(shade::RenderOptions& o) const {
    // One of --width and --height alone keeps the scene's aspect ratio.
    const auto other_side = [](int given, int along, int across, const char* flag, const char* side) {
        const double v = std::max(1.0, std::round(static_cast<double>(given) * across / along));
        if (v > 16384)
            throw CLI::ValidationError(flag, std::to_string(given) + " keeps the scene's aspect ratio only with a " +
                                                 side + " of " + exact(v) + ", more than 16384; give both sizes");
        return static_cast<int>(v);
    };
    if (*o_width && !*o_height) o.height = other_side(width, o.width, o.height, "--width", "height");
    if (*o_height && !*o_width) o.width = other_side(height, o.height, o.width, "--height", "width");
    if (*o_width) o.width = width;
    if (*o_height) o.height = height;
    if (*o_shading) o.shading = enum_of<shade::ShadingFrequency>(shading, shade::kShadingNames);
    if (*o_spp) o.spp = spp;
    if (*o_threads) o.threads = threads;
    if (*o_exposure) o.sensor.exposure = exposure;
    if (*o_tonemap) shade::parse_tonemap(tonemap, o.sensor.tonemap);
    if (*o_white) o.sensor.white = white;
    if (*o_lighting) o.lighting = enum_of<shade::LightingEquation>(lighting, shade::kLightingNames);
    if (*o_math) o.math = enum_of<shade::MathMode>(math, shade::kMathNames);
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

void RenderFlags::apply(shade::Scene& s) const {
    if ((*o_aperture || *o_focus) && s.camera.type != shade::Camera::Type::perspective)
        throw CLI::ValidationError(*o_aperture ? "--aperture" : "--focus-distance",
                                   "only a perspective camera has a lens");
    if (*o_fov && s.camera.type != shade::Camera::Type::perspective)
        throw CLI::ValidationError("--fov", "only a perspective camera has a field of view");
    if (*o_fov) s.camera.fov = shade::radians(fov);
    if (*o_env)
        s.environment.image = std::make_shared<const shade::EnvironmentImage>(shade::load_environment_image(env));
    if (*o_aperture) s.camera.aperture = aperture;
    if (*o_focus) s.camera.focus_distance = focus_distance;
    if (!*o_model) return;
    const auto to = enum_of<shade::ReflectionModel>(model, shade::kReflectionModelNames);
    for (shade::Material& m : s.materials) m = shade::convert_model(m, to);
}

shade::Scene RenderFlags::load(const std::string& path, shade::RenderOptions& o, shade::Warnings* warnings,
                               const std::vector<shade::SceneOverride>& extra) const {
    o.allow_outside_paths = allow_outside_paths;
    o.ground = ground;
    o.z_up = up == "z";
    o.model_camera = camera == "auto" ? -1 : camera == "file" ? 0 : static_cast<int>(std::stod(camera));
    if (*o_up || *o_camera) { // only a model file given directly has no placement of its own
        const std::string ext = shade::lower_extension(path);
        if (std::find(std::begin(shade::kModelExtensions), std::end(shade::kModelExtensions), ext) ==
            std::end(shade::kModelExtensions))
            throw CLI::ValidationError(*o_up ? "--up" : "--camera",
                                       "applies to a model file given directly; a scene file places its objects "
                                       "and camera itself (rotate the object, edit its camera)");
    }
    o.spp = o.max_depth = shade::kUnsetOption;
    std::vector<shade::SceneOverride> all = overrides();
    all.insert(all.end(), extra.begin(), extra.end());
    shade::Scene scene;
    try {
        scene = shade::load_scene(path, o, warnings, all);
    } catch (const shade::InputError& e) { // a problem with a --set value is pointed at the argument
        std::vector<shade::Diagnostic> ds = e.diagnostics();
        for (shade::Diagnostic& d : ds)
            for (const shade::SceneOverride& x : all)
                if (d.message.starts_with(x.path) && d.message.size() > x.path.size() &&
                    std::string_view(":.[ ").find(d.message[x.path.size()]) != std::string_view::npos)
                    d = {"--set " + x.path + "=" + x.value, 0, 0, d.message};
        throw shade::InputError(std::move(ds));
    }
    apply(o);
    apply(scene);
    if (std::string msg = shade::settle_options(o); !msg.empty()) {
        if (*o_spp) throw CLI::ValidationError("--spp", msg);
        throw shade::InputError(shade::Diagnostic{path, 0, 0, "render.spp: " + msg});
    }
    return scene;
}

void OutputFlags::bind(CLI::App* app) {
    o_bits = app->add_option("--bit-depth", bits, "PNG bits per channel")->check(one_of({"8", "16"}));
    o_exr_half = app->add_flag("--exr-half", exr_half, "EXR as 16-bit half floats");
    o_alpha = app->add_flag("--alpha", alpha, "write the coverage as alpha (PNG, EXR)");
    o_jpeg_quality = app->add_option("--jpeg-quality", jpeg_quality, "JPEG quality")->check(number(1, 100, true));
}

std::vector<std::string> OutputFlags::ignored(const std::string& out) const {
    const std::string ext = shade::lower_extension(out);
    const bool png = ext == ".png", jpeg = ext == ".jpg" || ext == ".jpeg", exr = ext == ".exr";
    std::vector<std::string> w;
    const std::string to = " is ignored for " + ext + " (";
    if (*o_alpha && alpha && !png && !exr) w.push_back("--alpha" + to + "alpha is written to .png and .exr)");
    if (*o_bits && bits == 16 && !png) w.push_back("--bit-depth 16" + to + "16 bits are written to .png)");
    if (*o_exr_half && exr_half && !exr) w.push_back("--exr-half" + to + "half floats are written to .exr)");
    if (*o_jpeg_quality && !jpeg) w.push_back("--jpeg-quality" + to + "it sets the quality of .jpg)");
    return w;
}

void check_request_size(const shade::RenderOptions& o) {
    const double pixels = static_cast<double>(o.width) * o.height, samples = pixels * o.spp;
    // What a frame holds per pixel: the film (radiance and coverage), the display image and its
    // quantised copy, and for the path tracer its running sums (sum, sum of squares, hits) and
    // those of the block in progress.
    double per_pixel = sizeof(shade::Rgb) + sizeof(float) + 4 * sizeof(float) + 4 * sizeof(std::uint16_t);
    if (o.renderer == shade::Renderer::path) per_pixel += 2 * 7 * sizeof(double);
    const double bytes = pixels * per_pixel;
    const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
    const std::string what =
        std::to_string(o.width) + "x" + std::to_string(o.height) + " at " + std::to_string(o.spp) + " spp";
    char gb[64];
    std::snprintf(gb, sizeof gb, "%.1f GB", bytes / 1e9);
    if (memory > 0 && bytes > 0.8 * memory) {
        char have[32];
        std::snprintf(have, sizeof have, "%.1f GB", memory / 1e9);
        throw shade::IoError(what + " needs about " + gb + " of memory for its buffers; this machine has " + have);
    }
    constexpr double kMaxSamples = 4294967296.0; // 2^32 samples per frame
    if (o.renderer != shade::Renderer::path && samples > kMaxSamples)
        throw shade::IoError(
            what + " is " + exact(samples) + " samples in one frame (buffers: about " + gb +
            "), more than the 4294967296 (2^32) a raster or trace frame takes; lower --spp or the size");
}

void check_output(const std::string& out, std::span<const std::string_view> extensions,
                  const std::vector<std::string>& inputs) {
    const std::string ext = shade::lower_extension(out);
    if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end())
        throw UsageError(out + ": unknown output format '" + std::filesystem::path(out).extension().string() +
                         "' (expected " + shade::choice_list(extensions) + ")");
    shade::check_output_path(out);
    for (const std::string& in : inputs) {
        std::error_code ec;
        if (std::filesystem::equivalent(in, out, ec))
            throw shade::IoError(out + ": cannot write: it is the input file '" + in + "'; choose another output");
    }
}

extern "C" void on_fatal_signal(int sig) {
    shade::remove_partial_outputs();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void remove_partial_outputs_on_signals() {
    for (int sig : {SIGTERM, SIGHUP, SIGINT, SIGXFSZ}) std::signal(sig, on_fatal_signal);
}

} // namespace shade::app
