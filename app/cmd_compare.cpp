// `shade compare`: two images' RMSE, PSNR, SSIM and maximum error, a difference heat map and a
// threshold for scripts (exit 3 when the images differ beyond it).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>

#include "cli.h"
#include "shade/compare.h"

namespace shade::app {

namespace {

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
