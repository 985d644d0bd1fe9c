// `shade compare`: two images' RMSE, PSNR, SSIM and maximum error, a difference heat map and a
// threshold for scripts (exit 3 when the images differ beyond it).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <variant>

#include "cli.h"
#include "shade/compare.h"

namespace shade::app {

namespace {

int run_compare(const std::string& a_path, const std::string& b_path, const std::string& diff_path,
                const std::string& metric, double threshold, bool has_threshold, const shade::SensorSettings& sensor) {
    std::variant<shade::Film, shade::DisplayImage> a = shade::read_image(a_path), b = shade::read_image(b_path);
    const bool hdr = std::holds_alternative<shade::Film>(a) && std::holds_alternative<shade::Film>(b);
    // Mixed HDR and display images are compared as display values: the HDR one through the sensor.
    for (auto* image : {&a, &b})
        if (const auto* film = std::get_if<shade::Film>(image); film && !hdr) *image = shade::develop(*film, sensor);
    float peak = 1;
    if (hdr) {
        peak = 0;
        for (const shade::Rgb& c : std::get<shade::Film>(a).pixels) peak = std::max(peak, shade::max_component(c));
        if (!(peak > 0)) peak = 1;
    }
    // Both films or both display images from here on.
    const auto both = [&](auto&& f) {
        return hdr ? f(std::get<shade::Film>(a), std::get<shade::Film>(b))
                   : f(std::get<shade::DisplayImage>(a), std::get<shade::DisplayImage>(b));
    };
    const int width = std::visit([](const auto& i) { return i.width; }, a);
    const int height = std::visit([](const auto& i) { return i.height; }, a);
    shade::ImageDifference d;
    try {
        d = both([&](const auto& x, const auto& y) { return shade::compare_images(x, y, peak); });
    } catch (const std::invalid_argument& e) {
        say("error", a_path + " vs " + b_path + ": " + e.what());
        return kExitFailure;
    }
    std::printf("compare    %s vs %s (%dx%d, %s values, peak %g)\n", a_path.c_str(), b_path.c_str(), width, height,
                hdr ? "linear" : "display", peak);
    std::printf("RMSE       %.6g\nPSNR       %.4g dB\nSSIM       %.6f\nmax error  %.6g\n", d.rmse, d.psnr, d.ssim,
                d.max_error);
    if (!diff_path.empty()) {
        const float scale = static_cast<float>(d.max_error > 0 ? d.max_error : 1);
        const shade::DisplayImage heat =
            both([&](const auto& x, const auto& y) { return shade::difference_heatmap(x, y, scale); });
        shade::write_display_image(heat, diff_path, {}, false);
        std::printf("diff       %s (black = 0, white = %g)\n", diff_path.c_str(), d.max_error);
    }
    if (!has_threshold) return kExitOk;
    const double value = metric == "psnr" ? d.psnr : metric == "ssim" ? d.ssim : metric == "max" ? d.max_error : d.rmse;
    // Written so that a NaN metric (an image with NaN pixels) fails: it is neither >= nor <=.
    const bool fails = (metric == "psnr" || metric == "ssim") ? !(value >= threshold) : !(value <= threshold);
    std::printf("threshold  %s %s %g: %s\n", metric.c_str(),
                (metric == "psnr" || metric == "ssim") ? ">=" : "<=", threshold, fails ? "FAILED" : "passed");
    return fails ? kExitDifferent : kExitOk;
}

class CompareCommand final : public Command {
  public:
    CLI::App* bind(CLI::App& app) override {
        auto* compare = app.add_subcommand("compare", "compare two images: RMSE, PSNR, SSIM, maximum error");
        compare->add_option("reference", cmp_a, "reference image")->required();
        compare->add_option("test", cmp_b, "image to compare")->required();
        compare->add_option("--diff", diff_path, "write a heat map of the difference");
        o_threshold = compare->add_option("--threshold", threshold, "exit 3 when the metric is worse than this")
                          ->check(number(-std::numeric_limits<double>::max(), std::numeric_limits<double>::max()));
        compare->add_option("--metric", metric, "metric of --threshold")
            ->check(one_of({"rmse", "psnr", "ssim", "max"}));
        compare->add_option("--exposure", cmp_exposure, "sensor for an HDR image compared with a display image")
            ->check(number(-64, 64));
        compare->add_option("--tonemap", cmp_tonemap, "tone curve for that")
            ->check(one_of(names(shade::kToneMapNames)));
        return compare;
    }

    int run() override {
        if (!diff_path.empty()) {
            check_output(diff_path, shade::kImageExtensions, {cmp_a, cmp_b}); // never over an input
            check_output(diff_path, shade::kDisplayImageExtensions, {});      // a picture: .png or .jpg
        }
        shade::SensorSettings sensor{cmp_exposure, shade::ToneMap::clamp, INFINITY, false};
        if (!cmp_tonemap.empty()) shade::parse_tonemap(cmp_tonemap, sensor.tonemap);
        return run_compare(cmp_a, cmp_b, diff_path, metric, threshold, o_threshold->count() > 0, sensor);
    }

  private:
    std::string cmp_a, cmp_b, diff_path, metric = "rmse", cmp_tonemap;
    double threshold = 0;
    float cmp_exposure = 0;
    CLI::Option* o_threshold = nullptr;
};

} // namespace

std::unique_ptr<Command> make_compare_command() { return std::make_unique<CompareCommand>(); }

} // namespace shade::app
