// SVG plots (see plot.h): a small line-chart writer and the two figures.
#include "plot.h"

#include <cmath>
#include <cstdio>

#include "shade/shading.h"

namespace shade::app {

namespace {

struct Series {
    std::string name;
    std::vector<std::pair<float, float>> points;
    std::string color;
    bool dashed = false;
};

std::string hex(Rgb c) {
    char b[8];
    std::snprintf(b, sizeof b, "#%02x%02x%02x", static_cast<int>(std::lround(srgb_encode(c.x) * 255)),
                  static_cast<int>(std::lround(srgb_encode(c.y) * 255)),
                  static_cast<int>(std::lround(srgb_encode(c.z) * 255)));
    return b;
}

std::string chart(const std::string& title, const std::string& xlabel, const std::string& ylabel, float xmax,
                  const std::vector<Series>& series) {
    const int W = 720, H = 480, L = 70, R = 190, T = 40, B = 60;
    const float pw = W - L - R, ph = H - T - B;
    auto X = [&](float x) { return L + x / xmax * pw; };
    auto Y = [&](float y) { return T + (1 - y) * ph; };
    std::string s;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" "
                  "font-family=\"DejaVu Sans, sans-serif\" font-size=\"13\">\n<rect width=\"100%%\" height=\"100%%\" "
                  "fill=\"white\"/>\n",
                  W, H, W, H);
    s += buf;
    std::snprintf(buf, sizeof buf, "<text x=\"%d\" y=\"24\" font-size=\"16\">%s</text>\n", L, title.c_str());
    s += buf;
    const int xticks = std::fmod(xmax, 9.0f) == 0 ? 9 : 10;
    for (int i = 0; i <= 10; ++i) { // grid and ticks
        const float y = i / 10.0f, x = xmax * std::min(i, xticks) / static_cast<float>(xticks);
        std::snprintf(buf, sizeof buf,
                      "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#ddd\"/><text x=\"%g\" y=\"%g\" "
                      "text-anchor=\"end\">%.1f</text>\n",
                      X(0), Y(y), X(xmax), Y(y), X(0) - 6, Y(y) + 4, y);
        s += buf;
        std::snprintf(buf, sizeof buf,
                      "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#ddd\"/><text x=\"%g\" y=\"%g\" "
                      "text-anchor=\"middle\">%g</text>\n",
                      X(x), Y(0), X(x), Y(1), X(x), Y(0) + 18, std::round(x * 10) / 10);
        s += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%d\" y=\"%d\" width=\"%g\" height=\"%g\" fill=\"none\" stroke=\"black\"/>\n"
                  "<text x=\"%g\" y=\"%d\" text-anchor=\"middle\">%s</text>\n"
                  "<text transform=\"translate(20 %g) rotate(-90)\" text-anchor=\"middle\">%s</text>\n",
                  L, T, pw, ph, L + pw / 2, H - 16, xlabel.c_str(), T + ph / 2, ylabel.c_str());
    s += buf;
    for (std::size_t k = 0; k < series.size(); ++k) {
        const Series& sr = series[k];
        s += "<polyline fill=\"none\" stroke=\"" + sr.color + "\" stroke-width=\"2\"" +
             (sr.dashed ? " stroke-dasharray=\"6 4\"" : "") + " points=\"";
        for (auto [x, y] : sr.points) {
            std::snprintf(buf, sizeof buf, "%.2f,%.2f ", X(x), Y(y));
            s += buf;
        }
        s += "\"/>\n";
        const float ly = T + 10 + 20.0f * k;
        std::snprintf(buf, sizeof buf,
                      "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"%s\" stroke-width=\"2\"%s/><text "
                      "x=\"%g\" y=\"%g\">%s</text>\n",
                      X(xmax) + 12, ly, X(xmax) + 36, ly, sr.color.c_str(),
                      sr.dashed ? " stroke-dasharray=\"6 4\"" : "", X(xmax) + 42, ly + 4, sr.name.c_str());
        s += buf;
    }
    return s + "</svg>\n";
}

} // namespace

std::string fresnel_plot_svg() {
    std::vector<Series> series;
    auto curve = [](auto f) {
        std::vector<std::pair<float, float>> p;
        for (int i = 0; i <= 180; ++i) {
            const float deg = i * 0.5f;
            p.push_back({deg, f(std::cos(radians(deg)))});
        }
        return p;
    };
    series.push_back({"glass (1.5)", curve([](float c) { return fresnel_dielectric(c, 1.5f); }), "#3b7dd8"});
    series.push_back({"water (1.333)", curve([](float c) { return fresnel_dielectric(c, 1.333f); }), "#19a7a7"});
    for (const MeasuredMetal& m : measured_metals()) {
        const Rgb f0{fresnel_conductor(1, m.eta.x, m.k.x), fresnel_conductor(1, m.eta.y, m.k.y),
                     fresnel_conductor(1, m.eta.z, m.k.z)};
        series.push_back({m.name, curve([&](float c) {
                              return luminance({fresnel_conductor(c, m.eta.x, m.k.x),
                                                fresnel_conductor(c, m.eta.y, m.k.y),
                                                fresnel_conductor(c, m.eta.z, m.k.z)});
                          }),
                          hex(f0 * 0.45f)}); // darkened so that bright metals show on white
    }
    const MeasuredMetal* au = find_metal("gold");
    series.push_back({"gold, lecture approx.", curve([&](float c) {
                          return luminance({fresnel_conductor_approx(c, au->eta.x, au->k.x),
                                            fresnel_conductor_approx(c, au->eta.y, au->k.y),
                                            fresnel_conductor_approx(c, au->eta.z, au->k.z)});
                      }),
                      "#000000", true});
    return chart("Fresnel reflectance (luminance of RGB for metals)", "angle of incidence (degrees)", "reflectance", 90,
                 series);
}

std::string spot_plot_svg(float cutoff_degrees, const std::vector<float>& exponents) {
    std::vector<Series> series;
    const char* colors[] = {"#3b7dd8", "#d8503b", "#2a9d4a", "#8e44ad", "#d89b3b", "#555555"};
    const float cos_cut = std::cos(radians(cutoff_degrees)), xmax = std::min(90.0f, cutoff_degrees * 1.5f + 5);
    for (std::size_t k = 0; k < exponents.size(); ++k) {
        Series s{"exponent " + std::to_string(static_cast<int>(exponents[k])), {}, colors[k % 6]};
        for (int i = 0; i <= 400; ++i) {
            const float deg = xmax * i / 400.0f;
            s.points.push_back({deg, spot_factor(std::cos(radians(deg)), cos_cut, exponents[k])});
        }
        series.push_back(std::move(s));
    }
    char title[128];
    std::snprintf(title, sizeof title, "Spotlight falloff (cos theta)^exponent, cut-off %g degrees", cutoff_degrees);
    return chart(title, "angle from the spot axis (degrees)", "spot factor", xmax, series);
}

} // namespace shade::app
