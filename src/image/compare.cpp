// Image metrics (RMSE, PSNR, SSIM, maximum error) and the difference heat map.
#include "shade/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace shade {

namespace {
// SSIM of the luminance over one window with weights w (Wang, Bovik, Sheikh & Simoncelli 2004,
// "Image quality assessment: from error visibility to structural similarity", eq. 13).
double ssim_window(const std::vector<float>& a, const std::vector<float>& b, int width, int x0, int y0, int size,
                   const std::vector<double>& w, double c1, double c2) {
    double ma = 0, mb = 0;
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const std::size_t k = static_cast<std::size_t>(y0 + j) * width + (x0 + i);
            ma += w[j * size + i] * a[k];
            mb += w[j * size + i] * b[k];
        }
    double va = 0, vb = 0, cov = 0;
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const std::size_t k = static_cast<std::size_t>(y0 + j) * width + (x0 + i);
            const double da = a[k] - ma, db = b[k] - mb;
            va += w[j * size + i] * da * da;
            vb += w[j * size + i] * db * db;
            cov += w[j * size + i] * da * db;
        }
    return ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
}

// Both kinds of image seen the same way, without converting one into the other: size and the
// RGB triple of pixel i (a film's radiance, a display image's values; alpha left out).
struct Pixels {
    int width = 0, height = 0;
    std::size_t count = 0;
    const Film* film = nullptr;
    const DisplayImage* display = nullptr;
    explicit Pixels(const Film& f) : width(f.width), height(f.height), count(f.pixels.size()), film(&f) {}
    explicit Pixels(const DisplayImage& d)
        : width(d.width), height(d.height), count(d.values.size() / d.channels()), display(&d) {}
    Rgb operator[](std::size_t i) const {
        if (film) return film->pixels[i];
        const float* v = display->values.data() + display->channels() * i;
        return {v[0], v[1], v[2]};
    }
};

ImageDifference compare(const Pixels& ref, const Pixels& test, float peak) {
    if (ref.width != test.width || ref.height != test.height)
        throw std::invalid_argument("the images differ in size: " + std::to_string(ref.width) + "x" +
                                    std::to_string(ref.height) + " and " + std::to_string(test.width) + "x" +
                                    std::to_string(test.height));
    ImageDifference d;
    double se = 0;
    bool nan = false;
    for (std::size_t i = 0; i < ref.count; ++i)
        for (int c = 0; c < 3; ++c) {
            const double e = static_cast<double>(ref[i][c]) - test[i][c];
            se += e * e;
            d.max_error = std::max(d.max_error, std::abs(e));
            if (std::isnan(e)) nan = true;
        }
    if (nan) d.max_error = std::numeric_limits<double>::quiet_NaN(); // std::max would drop it
    d.rmse = ref.count == 0 ? 0 : std::sqrt(se / (3.0 * static_cast<double>(ref.count)));
    d.psnr = d.rmse == 0 ? std::numeric_limits<double>::infinity() : 20 * std::log10(peak / d.rmse);

    std::vector<float> ya(ref.count), yb(ref.count);
    for (std::size_t i = 0; i < ref.count; ++i) {
        ya[i] = luminance(ref[i]);
        yb[i] = luminance(test[i]);
    }
    const double c1 = std::pow(0.01 * peak, 2), c2 = std::pow(0.03 * peak, 2);
    const int size = std::min({11, ref.width, ref.height});
    if (size <= 0) return d;
    std::vector<double> w(static_cast<std::size_t>(size) * size);
    if (size == 11) {
        double sum = 0;
        for (int j = 0; j < 11; ++j)
            for (int i = 0; i < 11; ++i)
                sum += w[j * 11 + i] = std::exp(-((i - 5) * (i - 5) + (j - 5) * (j - 5)) / (2 * 1.5 * 1.5));
        for (double& x : w) x /= sum;
        double total = 0;
        int count = 0;
        for (int y = 0; y + 11 <= ref.height; ++y)
            for (int x = 0; x + 11 <= ref.width; ++x, ++count)
                total += ssim_window(ya, yb, ref.width, x, y, 11, w, c1, c2);
        d.ssim = total / count;
    } else {
        // Small image: one uniform window over all of it.
        const int ww = ref.width, hh = ref.height;
        std::vector<double> uw(static_cast<std::size_t>(ww) * hh, 1.0 / (static_cast<double>(ww) * hh));
        double ma = 0, mb = 0;
        for (std::size_t k = 0; k < ya.size(); ++k) ma += uw[k] * ya[k], mb += uw[k] * yb[k];
        double va = 0, vb = 0, cov = 0;
        for (std::size_t k = 0; k < ya.size(); ++k) {
            va += uw[k] * (ya[k] - ma) * (ya[k] - ma);
            vb += uw[k] * (yb[k] - mb) * (yb[k] - mb);
            cov += uw[k] * (ya[k] - ma) * (yb[k] - mb);
        }
        d.ssim = ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
    }
    return d;
}

DisplayImage heatmap(const Pixels& a, const Pixels& b, float scale) {
    static const Rgb ramp[] = {{0, 0, 0}, {0.15f, 0, 0.35f}, {0.8f, 0.05f, 0.05f}, {1, 0.65f, 0}, {1, 1, 1}};
    DisplayImage out;
    out.width = a.width;
    out.height = a.height;
    out.values.assign(static_cast<std::size_t>(a.width) * a.height * 3, 0.0f);
    for (std::size_t i = 0; i < a.count && i < b.count; ++i) {
        float e = 0;
        for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(a[i][c] - b[i][c]));
        const float t = std::clamp(scale > 0 ? e / scale : 0.0f, 0.0f, 1.0f) * 4;
        const int k = std::min(static_cast<int>(t), 3);
        const Rgb c = lerp(ramp[k], ramp[k + 1], t - static_cast<float>(k));
        for (int j = 0; j < 3; ++j) out.values[3 * i + j] = c[j];
    }
    return out;
}
} // namespace

ImageDifference compare_images(const Film& ref, const Film& test, float peak) {
    return compare(Pixels(ref), Pixels(test), peak);
}
ImageDifference compare_images(const DisplayImage& ref, const DisplayImage& test, float peak) {
    return compare(Pixels(ref), Pixels(test), peak);
}

DisplayImage difference_heatmap(const Film& a, const Film& b, float scale) {
    return heatmap(Pixels(a), Pixels(b), scale);
}
DisplayImage difference_heatmap(const DisplayImage& a, const DisplayImage& b, float scale) {
    return heatmap(Pixels(a), Pixels(b), scale);
}

} // namespace shade
