// `shade render`: a scene or a model file to an image, or to debug views (--aov).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include "cli.h"
#include "distributed.h"
#include "render_film.h"
#include "shade/path.h"
#include "shade/trace.h"

namespace shade::app {

namespace {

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
        shade::ValueImage v;
        render_film(scene, o, progress, work, &v);
        progress.finish();
        images.push_back({std::string(kVarianceAov), std::move(v)}); // a value per pixel, covered or not
        if (!quiet) std::printf("variance of the mean: %s\n", work.c_str());
    }
    const std::filesystem::path out(out_path);
    if (shade::is_hdr_extension(out) && out.extension() == ".exr") {
        std::vector<shade::ExrLayer> layers;
        for (const auto& a : images)
            layers.push_back(
                {a.name, std::visit([](const auto& img) -> shade::ExrLayer::Image { return &img; }, a.image)});
        shade::write_exr_layers(layers, out);
        if (!quiet) std::printf("%zu debug views -> %s (EXR layers)\n", images.size(), out_path.c_str());
        return kExitOk;
    }
    // One file per view, all or nothing: every view is encoded before the first file appears.
    std::vector<std::pair<std::filesystem::path, std::string>> files;
    for (const auto& a : images) {
        const std::filesystem::path p =
            out.parent_path() / (out.stem().string() + "." + a.name + out.extension().string());
        // Radiance views are films: through the sensor to a display file, raw to an HDR one. Value
        // views: raw to an HDR file, to a display file as their values (aov_display_image).
        const bool hdr = shade::is_hdr_extension(out);
        if (const shade::Film* f = std::get_if<shade::Film>(&a.image))
            files.push_back({p, shade::encode_image(*f, p, o.sensor, output)});
        else {
            const shade::ValueImage& v = std::get<shade::ValueImage>(a.image);
            files.push_back(
                {p, hdr ? shade::encode_value_image(v, p)
                        : shade::encode_display_image(shade::aov_display_image(a.name, v), p, output, false)});
        }
    }
    shade::write_files_atomic(files);
    if (!quiet)
        for (std::size_t i = 0; i < images.size(); ++i)
            std::printf("%s -> %s\n", images[i].name.c_str(), files[i].first.string().c_str());
    return kExitOk;
}

class RenderCommand final : public Command {
  public:
    CLI::App* bind(CLI::App& app) override {
        auto* render = app.add_subcommand("render", "render a scene (.json) or a model (.obj) to an image");
        render->add_option("scene", scene_path, "scene file")->required();
        render->add_option("-o,--output", out_path,
                           "output image: " + shade::choice_list(shade::kImageExtensions) +
                               " (.png, .jpg sRGB; .exr, .hdr, .pfm linear)");
        render_flags.bind(render);
        output_flags.bind(render);
        std::vector<std::string> aov_names = names(shade::kAovNames);
        aov_names.push_back(std::string(kVarianceAov));
        aov_names.push_back("all");
        render->add_option("--aov", aov, "debug views instead of the picture: " + CLI::detail::join(aov_names, ","))
            ->delimiter(',')
            ->check(one_of(aov_names));
        render->add_flag("-q,--quiet", quiet, "no progress bar and no summary");
        return render;
    }

    bool distributed() const override { return true; }

    int run() override {
        using Clock = std::chrono::steady_clock;
        const int rank = shade::app::cluster_rank();
        if (rank != 0) quiet = true;
        if (out_path.empty()) out_path = std::filesystem::path(scene_path).stem().string() + ".png";
        on_every_rank([&] { check_output(out_path, shade::kImageExtensions, {scene_path}); });
        shade::RenderOptions options;
        shade::Warnings warnings;
        shade::Scene scene;
        const auto t_load = Clock::now();
        on_every_rank([&] {
            scene = render_flags.load(scene_path, options, &warnings);
            check_request_size(options);
        });
        const double load_seconds = seconds_since(t_load);
        if (rank == 0) {
            print_diagnostics(warnings, "warning");
            for (const std::string& w : output_flags.ignored(out_path)) say("warning", w);
            for (const std::string& w : shade::scene_warnings(scene, options)) say("warning", w);
        }
        if (options.renderer == shade::Renderer::path) {
            if (!quiet)
                for (const std::string& note : shade::path_notes(scene)) say("note", note);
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
        const auto t0 = Clock::now();
        std::string work;
        shade::Film film;
        // The rasterizer's buffers are freed when this command is done, not inside the frame's
        // time (giving 100 MB back to the system takes a few milliseconds).
        shade::Rasterizer raster;
        const bool tiles = shade::app::cluster_distributed() && options.renderer != shade::Renderer::path;
        on_every_rank([&] {
            shade::RenderOptions part = options;
            if (tiles) part.tile_stride = shade::app::cluster_size(), part.tile_offset = rank;
            film = render_film(scene, part, progress, work, nullptr, true, &raster);
        });
        if (tiles) gather_tiles(film);
        if (rank != 0) return kExitOk;
        const double seconds = seconds_since(t0);
        progress.finish();
        const auto t_write = Clock::now();
        shade::write_image(film, out_path, options.sensor, output_flags.options());
        const double write_seconds = seconds_since(t_write);
        if (!quiet)
            std::printf("%s: %dx%d, %zu triangles, %zu lights, %s, load %.3f s, render %.3f s, write %.3f s -> %s\n",
                        shade::printable(scene_path).c_str(), options.width, options.height, scene.triangle_count(),
                        scene.lights.size(), work.c_str(), load_seconds, seconds, write_seconds,
                        shade::printable(out_path).c_str());
        return kExitOk;
    }

  private:
    std::string scene_path, out_path;
    std::vector<std::string> aov;
    bool quiet = false;
    RenderFlags render_flags;
    OutputFlags output_flags;
};

} // namespace

std::unique_ptr<Command> make_render_command() { return std::make_unique<RenderCommand>(); }

} // namespace shade::app
