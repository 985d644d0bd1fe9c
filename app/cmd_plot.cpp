// `shade plot`: SVG plots of the shading core (app/plot.cpp draws them).
#include <cstdio>

#include "cli.h"
#include "plot.h"

namespace shade::app {

namespace {

class PlotCommand final : public Command {
  public:
    CLI::App* bind(CLI::App& app) override {
        auto* plot = app.add_subcommand("plot", "draw a plot of the shading core as SVG");
        plot->add_option("kind", plot_kind, "fresnel | spot")->required()->check(one_of({"fresnel", "spot"}));
        plot->add_option("-o,--output", plot_out, "SVG file (default: <kind>.svg)");
        plot->add_option("--cutoff", plot_cutoff, "spot: cut-off in degrees")->check(number(0.0, 90.0));
        plot->add_option("--exponents", plot_exponents, "spot: exponents")->delimiter(',')->check(number(0.0, 1e6));
        return plot;
    }

    int run() override {
        if (plot_out.empty()) plot_out = plot_kind + ".svg";
        static constexpr std::string_view kPlotExtensions[] = {".svg"};
        check_output(plot_out, kPlotExtensions, {});
        const std::string svg = plot_kind == "fresnel" ? shade::app::fresnel_plot_svg()
                                                       : shade::app::spot_plot_svg(plot_cutoff, plot_exponents);
        shade::write_file_atomic(plot_out, svg);
        std::printf("%s plot -> %s\n", plot_kind.c_str(), plot_out.c_str());
        return kExitOk;
    }

  private:
    std::string plot_kind, plot_out;
    float plot_cutoff = 30;
    std::vector<float> plot_exponents{1, 5, 20, 100};
};

} // namespace

std::unique_ptr<Command> make_plot_command() { return std::make_unique<PlotCommand>(); }

} // namespace shade::app
