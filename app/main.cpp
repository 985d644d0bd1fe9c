// The `shade` command line: flags -> RenderOptions -> library calls -> exit code. It binds
// flags and reports; it holds no rendering logic. Exit codes (docs/cli.md): 0 success,
// 1 bad input or failure, 2 bad usage.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <variant>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include "shade/io.h"
#include "shade/raster.h"
#include "shade/trace.h"
#include "shade/version.h"

namespace {

constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2;

template <std::size_t N> std::vector<std::string> names(const std::string_view (&n)[N]) {
    return {std::begin(n), std::end(n)};
}

template <class... F> struct Overload : F... { using F::operator()...; };
template <class... F> Overload(F...) -> Overload<F...>;

void print_diagnostics(const std::vector<shade::Diagnostic>& ds, const char* level) {
    for (const auto& d : ds) std::cerr << "shade: " << level << ": " << d.to_string() << "\n";
}

// A progress bar with ETA on stderr, drawn only when stderr is a terminal.
class Progress {
  public:
    explicit Progress(bool enabled) : m_enabled(enabled), m_start(std::chrono::steady_clock::now()) {}
    void operator()(float f) {
        if (!m_enabled) return;
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
        const int width = 30, filled = static_cast<int>(f * width);
        const double eta = f > 0 ? t * (1 - f) / f : 0;
        std::fprintf(stderr, "\r[%-*s] %3d%%  ETA %5.1f s", width, std::string(filled, '#').c_str(),
                     static_cast<int>(f * 100), eta);
        std::fflush(stderr);
    }
    void finish() {
        if (m_enabled) std::fprintf(stderr, "\r%*s\r", 60, "");
    }

  private:
    bool m_enabled;
    std::chrono::steady_clock::time_point m_start;
};

std::string describe(const shade::Light& l) {
    char buf[256];
    std::visit(Overload{
                   [&](const shade::DirectionalLight& d) {
                       std::snprintf(buf, sizeof buf, "directional  direction (%g, %g, %g)", d.direction.x,
                                     d.direction.y, d.direction.z);
                   },
                   [&](const shade::PointLight& p) {
                       std::snprintf(buf, sizeof buf, "point        position (%g, %g, %g), attenuation [%g, %g, %g]",
                                     p.position.x, p.position.y, p.position.z, p.attenuation.constant,
                                     p.attenuation.linear, p.attenuation.quadratic);
                   },
                   [&](const shade::SpotLight& s) {
                       std::snprintf(
                           buf, sizeof buf,
                           "spot         position (%g, %g, %g), direction (%g, %g, %g), cutoff %g deg, exponent %g",
                           s.position.x, s.position.y, s.position.z, s.direction.x, s.direction.y, s.direction.z,
                           shade::degrees(s.cutoff), s.exponent);
                   },
               },
               l);
    return buf;
}

int run_info(const std::string& path) {
    shade::RenderOptions options;
    shade::Warnings warnings;
    const shade::Scene scene = shade::load_scene(path, options, &warnings);
    const shade::Bounds3 b = scene.bounds();
    std::printf("scene      %s\n", path.c_str());
    std::printf("image      %d x %d, shading %s, lighting %s, %d spp\n", options.width, options.height,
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
    std::printf("lights     %zu\n", scene.lights.size());
    for (const auto& l : scene.lights) std::printf("  %s\n", describe(l).c_str());
    std::printf("materials  %zu\n", scene.materials.size());
    static constexpr const char* kModels[] = {"lambert", "phong", "blinn-phong"};
    for (const auto& m : scene.materials)
        std::printf("  %-12s %s, diffuse (%g, %g, %g), specular (%g, %g, %g), shininess %g\n", m.name.c_str(),
                    kModels[static_cast<int>(m.model)], m.diffuse.x, m.diffuse.y, m.diffuse.z, m.specular.x,
                    m.specular.y, m.specular.z, m.shininess);
    if (scene.lights.empty() && scene.ambient == shade::Rgb{0, 0, 0})
        warnings.push_back({path, 0, 0, "no lights and no ambient: only emission will show"});
    std::printf("problems   %zu\n", warnings.size());
    for (const auto& w : warnings) std::printf("  %s\n", w.to_string().c_str());
    return kExitOk;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"shade: the shading algorithms of computer graphics, faithfully, measurably and fast"};
    app.set_version_flag("--version", std::string("shade ") + SHADE_VERSION);
    app.require_subcommand(1);

    std::string scene_path, out_path;
    auto* render = app.add_subcommand("render", "render a scene (.json) or a model (.obj) to an image");
    render->add_option("scene", scene_path, "scene file")->required();
    render->add_option("-o,--output", out_path, "output image: .png (sRGB), .pfm or .exr (linear)");
    int width = 0, height = 0, spp = 1, threads = 0;
    float exposure = 0;
    std::string shading, tonemap, lighting, cull, two_sided;
    std::string renderer;
    int max_depth = 5, light_samples = 16;
    std::uint32_t seed = 0;
    bool quiet = false;
    auto* o_width = render->add_option("--width", width, "image width in pixels")->check(CLI::Range(1, 16384));
    auto* o_height = render->add_option("--height", height, "image height in pixels")->check(CLI::Range(1, 16384));
    auto* o_shading = render->add_option("--shading", shading, "shading frequency")
                          ->check(CLI::IsMember(names(shade::kShadingNames)));
    auto* o_spp = render->add_option("--spp", spp, "samples per pixel (1 = pixel centre)")->check(CLI::Range(1, 256));
    auto* o_threads = render->add_option("--threads", threads, "worker threads (0 = all)")->check(CLI::Range(0, 1024));
    auto* o_exposure =
        render->add_option("--exposure", exposure, "exposure in EV (radiance x 2^EV)")->check(CLI::Range(-64.0, 64.0));
    auto* o_tonemap =
        render->add_option("--tonemap", tonemap, "tone curve")->check(CLI::IsMember(names(shade::kToneMapNames)));
    auto* o_lighting = render->add_option("--lighting", lighting, "lighting equation")
                           ->check(CLI::IsMember(names(shade::kLightingNames)));
    auto* o_cull = render->add_option("--cull", cull, "face culling")->check(CLI::IsMember(names(shade::kCullNames)));
    auto* o_two_sided = render->add_option("--two-sided", two_sided, "light back faces with the flipped normal")
                            ->check(CLI::IsMember({"on", "off"}));
    auto* o_renderer = render->add_option("--renderer", renderer, "rasterizer or ray tracer")
                           ->check(CLI::IsMember(names(shade::kRendererNames)));
    auto* o_depth = render->add_option("--max-depth", max_depth, "ray tracer: bounces after the primary hit")
                        ->check(CLI::Range(0, 64));
    auto* o_light_samples = render->add_option("--light-samples", light_samples, "ray tracer: samples per spherical light")
                                ->check(CLI::Range(1, 4096));
    auto* o_seed = render->add_option("--seed", seed, "ray tracer: random seed");
    render->add_flag("-q,--quiet", quiet, "no progress bar and no summary");

    auto* info = app.add_subcommand("info", "describe a scene: triangles, lights, materials, bounds, problems");
    std::string info_path;
    info->add_option("scene", info_path, "scene file")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {
        return app.exit(e) == 0 ? kExitOk : kExitUsage;
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return kExitUsage;
    }

    try {
        if (*info) return run_info(info_path);

        shade::RenderOptions options;
        shade::Warnings warnings;
        const shade::Scene scene = shade::load_scene(scene_path, options, &warnings);
        print_diagnostics(warnings, "warning");
        // Flags override the file's settings.
        if (*o_width) options.width = width;
        if (*o_height) options.height = height;
        if (*o_shading)
            options.shading = static_cast<shade::ShadingFrequency>(shade::find_name(shading, shade::kShadingNames));
        if (*o_spp) options.spp = spp;
        if (*o_threads) options.threads = threads;
        if (*o_exposure) options.sensor.exposure = exposure;
        if (*o_tonemap) shade::parse_tonemap(tonemap, options.sensor.tonemap);
        if (*o_lighting)
            options.lighting = static_cast<shade::LightingEquation>(shade::find_name(lighting, shade::kLightingNames));
        if (*o_cull) options.cull = static_cast<shade::CullMode>(shade::find_name(cull, shade::kCullNames));
        if (*o_two_sided) options.two_sided = two_sided == "on";
        if (*o_renderer)
            options.renderer = static_cast<shade::Renderer>(shade::find_name(renderer, shade::kRendererNames));
        if (*o_depth) options.max_depth = max_depth;
        if (*o_light_samples) options.light_samples = light_samples;
        if (*o_seed) options.seed = seed;
        if (out_path.empty()) out_path = std::filesystem::path(scene_path).stem().string() + ".png";
        const std::string ext = std::filesystem::path(out_path).extension().string();
        if (std::find(std::begin(shade::kImageExtensions), std::end(shade::kImageExtensions), ext) ==
            std::end(shade::kImageExtensions)) {
            std::cerr << "shade: error: " << out_path << ": unknown output format '" << ext
                      << "' (expected .png, .pfm or .exr)\n";
            return kExitUsage;
        }

        Progress progress(!quiet && ::isatty(2));
        const auto t0 = std::chrono::steady_clock::now();
        std::string work;
        shade::Film film;
        if (options.renderer == shade::Renderer::trace) {
            shade::TraceStats stats;
            film = shade::render_trace(scene, options, [&](float f) { progress(f); }, &stats);
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            char buf[160];
            std::snprintf(buf, sizeof buf, "ray tracer, depth %d, %.3g rays (%.3g rays/s)", options.max_depth,
                          static_cast<double>(stats.rays), static_cast<double>(stats.rays) / seconds);
            work = buf;
        } else {
            shade::RasterStats stats;
            film = shade::render_raster(scene, options, [&](float f) { progress(f); }, &stats);
            work = std::string(shade::kShadingNames[static_cast<int>(options.shading)]) + " shading";
        }
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress.finish();
        shade::write_image(film, out_path, options.sensor);
        if (!quiet)
            std::printf("%s: %dx%d, %zu triangles, %zu lights, %s, %d spp, %.3f s -> %s\n", scene_path.c_str(),
                        options.width, options.height, scene.triangle_count(), scene.lights.size(), work.c_str(),
                        options.spp, seconds, out_path.c_str());
        return kExitOk;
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
