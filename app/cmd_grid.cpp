// `shade grid`: every combination of varied scene fields rendered as one labelled contact sheet.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include "cli.h"
#include "distributed.h"
#include "render_film.h"
#include "sheet.h"

namespace shade::app {

namespace {

// The largest contact sheet side written, in pixels.
constexpr int kMaxSheetSide = 16384;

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
    const bool progress = !quiet && ::isatty(2); // progress only to a terminal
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
            check_request_size(o);
            if (i == 0) { // the sheet's size follows from the first cell's: refused before any work
                const auto [w, h] = shade::app::sheet_size(
                    count, static_cast<int>(axes.empty() ? 1 : axes[0].values.size()), o.width, o.height, true);
                if (w > kMaxSheetSide || h > kMaxSheetSide)
                    throw shade::IoError(std::to_string(count) + " cells of " + std::to_string(o.width) + "x" +
                                         std::to_string(o.height) + " make a " + std::to_string(w) + "x" +
                                         std::to_string(h) + " contact sheet, more than " +
                                         std::to_string(kMaxSheetSide) + " pixels a side (about " +
                                         std::to_string(static_cast<long long>(double(w) * h * 3 * 4 / 1e6)) +
                                         " MB); lower --width/--height");
            }
            std::string work;
            Progress silent(false);
            shade::Film film = render_film(scene, o, silent, work);
            film.alpha.clear();
            cells[i].image = shade::develop(film, o.sensor);
            dither[i] = o.sensor.dither ? 1 : 0;
            if (progress) std::fprintf(stderr, "\r%zu/%zu", i + 1, count);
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
    const bool dither_sheet = count > 0 && dither[count - 1] != 0; // as the last cell's options say
    if (progress) std::fprintf(stderr, "\r%*s\r", 20, "");
    std::string title = std::filesystem::path(scene_path).filename().string() + ":";
    for (const Axis& a : axes) title += " " + a.path;
    const shade::DisplayImage sheet =
        shade::app::contact_sheet(cells, static_cast<int>(axes.empty() ? 1 : axes[0].values.size()), title, font);
    shade::write_display_image(sheet, out_path, {}, dither_sheet);
    if (!quiet)
        std::printf("%s: %zu renders in %.2f s -> %s (%dx%d)\n", scene_path.c_str(), count, seconds_since(t0),
                    out_path.c_str(), sheet.width, sheet.height);
    return kExitOk;
}

class GridCommand final : public Command {
  public:
    CLI::App* bind(CLI::App& app) override {
        auto* grid =
            app.add_subcommand("grid", "render every combination of varied scene fields as one labelled contact sheet");
        grid->add_option("scene", grid_scene, "scene file")->required();
        grid->add_option("--vary", vary, "PATH=V1,V2,... (repeatable; the first runs along the columns)")
            ->required()
            ->allow_extra_args(false);
        grid->add_option("-o,--output", grid_out, "contact sheet (.png or .jpg)");
        grid_flags.bind(grid);
        grid->add_flag("-q,--quiet", quiet, "no progress and no summary");
        return grid;
    }

    bool distributed() const override { return true; }

    int run() override {
        const int rank = shade::app::cluster_rank();
        if (rank != 0) quiet = true;
        on_every_rank([&] { check_output(grid_out, shade::kDisplayImageExtensions, {grid_scene}); });
        return run_grid(grid_scene, vary, grid_flags, grid_out, quiet);
    }

  private:
    std::string grid_scene, grid_out = "grid.png";
    std::vector<std::string> vary;
    RenderFlags grid_flags;
    bool quiet = false;
};

} // namespace

std::unique_ptr<Command> make_grid_command() { return std::make_unique<GridCommand>(); }

} // namespace shade::app
