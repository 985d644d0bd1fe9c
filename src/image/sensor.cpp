// The sensor: exposure, tone curves, the sRGB encoding and quantisation with dither. Films
// stay linear; this is the only place where radiance becomes a display value.
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "shade/image.h"

#include "math/fast_math.h"

namespace shade {

namespace {

float curve_narkowicz(float x) {
    // Narkowicz 2015; his input scale of 0.6 matches the ACES reference at mid-grey.
    const float y = x * 0.6f;
    return std::clamp(y * (2.51f * y + 0.03f) / (y * (2.43f * y + 0.59f) + 0.14f), 0.0f, 1.0f);
}

Rgb mul(const float (&m)[3][3], Rgb v) {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

// AgX (T. Sobotka), as fitted by B. Wrensch, "Minimal AgX implementation" (2023): an inset matrix,
// log2 encoding over [-12.47393, 4.026069] EV, a 6th-order polynomial sigmoid, the outset matrix
// and a 2.2 power back to display-linear. Matrices written row by row.
Rgb curve_agx(Rgb c) {
    static const float inset[3][3] = {{0.842479062253094f, 0.0784335999999992f, 0.0792237451477643f},
                                      {0.0423282422610123f, 0.878468636469772f, 0.0791661274605434f},
                                      {0.0423756549057051f, 0.0784336f, 0.879142973793104f}};
    static const float outset[3][3] = {{1.19687900512017f, -0.0980208811401368f, -0.0990297440797205f},
                                       {-0.0528968517574562f, 1.15190312990417f, -0.0989611768448433f},
                                       {-0.0529716355144438f, -0.0980434501171241f, 1.15107367264116f}};
    const float min_ev = -12.47393f, max_ev = 4.026069f;
    Rgb v = mul(inset, c);
    for (int i = 0; i < 3; ++i) {
        const float e = std::clamp(std::log2(std::max(v[i], 1e-10f)), min_ev, max_ev);
        const float x = (e - min_ev) / (max_ev - min_ev);
        const float x2 = x * x, x4 = x2 * x2;
        v[i] =
            15.5f * x4 * x2 - 40.14f * x4 * x + 31.96f * x4 - 6.868f * x2 * x + 0.4298f * x2 + 0.1191f * x - 0.00232f;
    }
    v = mul(outset, v);
    for (int i = 0; i < 3; ++i) v[i] = std::pow(std::clamp(v[i], 0.0f, 1.0f), 2.2f);
    return v;
}

// Khronos PBR Neutral tone mapper (Khronos 3D Commerce, 2024): colours below 0.76 pass through
// (less a small black-point offset), brighter ones are compressed towards 1 and desaturated.
Rgb curve_neutral(Rgb c) {
    const float start = 0.8f - 0.04f, desaturation = 0.15f;
    const float x = std::min(c.x, std::min(c.y, c.z));
    const float offset = x < 0.08f ? x - 6.25f * x * x : 0.04f;
    c -= Rgb{offset, offset, offset};
    const float peak = max_component(c);
    if (peak < start) return max(c, Rgb{0, 0, 0});
    const float d = 1 - start;
    const float new_peak = 1 - d * d / (peak + d - start);
    c *= new_peak / peak;
    const float g = 1 - 1 / (desaturation * (peak - new_peak) + 1);
    return max(lerp(c, Rgb{new_peak, new_peak, new_peak}, g), Rgb{0, 0, 0});
}

// Triangular-PDF noise in (-1, 1) from a hash of (pixel, channel).
float tpdf(std::uint64_t index) {
    std::uint64_t z = index * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    const float a = static_cast<float>(z & 0xFFFFFF) * 0x1p-24f,
                b = static_cast<float>((z >> 24) & 0xFFFFFF) * 0x1p-24f;
    return a + b - 1;
}

template <class T> std::vector<T> quantize(const DisplayImage& img, float max, bool dither) {
    std::vector<T> out(img.values.size());
    // Each value depends only on its index (the dither too): any split over threads gives the same bytes.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, img.values.size(), 1 << 16), [&](const auto& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const float v = std::clamp(img.values[i], 0.0f, 1.0f);
            float q = v * max + 0.5f;
            if (dither && v > 0 && v < 1) q += tpdf(i);
            out[i] = static_cast<T>(std::clamp(std::floor(q), 0.0f, max));
        }
    });
    return out;
}

} // namespace

Rgb tonemap(const SensorSettings& s, Rgb c) {
    for (int i = 0; i < 3; ++i)
        if (!(c[i] > 0)) c[i] = 0; // negatives and NaN
    switch (s.tonemap) {
    case ToneMap::clamp:
        return min(c, Rgb{1, 1, 1});
    case ToneMap::reinhard: {
        const float inv_w2 = std::isinf(s.white) ? 0.0f : 1 / (s.white * s.white);
        Rgb r;
        for (int i = 0; i < 3; ++i)
            r[i] = std::isinf(c[i]) ? 1.0f : std::min(1.0f, c[i] * (1 + c[i] * inv_w2) / (1 + c[i]));
        return r;
    }
    case ToneMap::aces:
        return {curve_narkowicz(c.x), curve_narkowicz(c.y), curve_narkowicz(c.z)};
    case ToneMap::agx:
        return curve_agx(min(c, Rgb{1e30f, 1e30f, 1e30f}));
    case ToneMap::neutral:
        return min(curve_neutral(min(c, Rgb{1e30f, 1e30f, 1e30f})), Rgb{1, 1, 1});
    }
    return {0, 0, 0};
}

DisplayImage develop(const Film& film, const SensorSettings& s) {
    DisplayImage img;
    img.width = film.width;
    img.height = film.height;
    img.has_alpha = !film.alpha.empty();
    const int ch = img.channels();
    img.values.resize(film.pixels.size() * ch);
    const float scale = std::exp2(s.exposure);
    // Per pixel and independent: split over threads (large pictures, docs/performance.md#writing-png).
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, film.pixels.size(), 1 << 14), [&](const auto& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            Rgb c = film.pixels[i];
            if (img.has_alpha) {
                const float a = std::clamp(film.alpha[i], 0.0f, 1.0f);
                c = a > 0 ? c / a : Rgb{0, 0, 0}; // straight alpha
                img.values[ch * i + 3] = a;
            }
            const Rgb t = tonemap(s, c * scale);
            // The fast encoding: within 2e-6 of srgb_encode, far below a 16-bit step (theory.md#fast-math).
            for (int k = 0; k < 3; ++k) img.values[ch * i + k] = fast::srgb_encode(t[k]);
        }
    });
    return img;
}

std::vector<std::uint8_t> quantize8(const DisplayImage& img, bool dither) {
    return quantize<std::uint8_t>(img, 255, dither);
}
std::vector<std::uint16_t> quantize16(const DisplayImage& img, bool dither) {
    return quantize<std::uint16_t>(img, 65535, dither);
}

bool parse_tonemap(std::string_view name, ToneMap& out) {
    for (std::size_t i = 0; i < std::size(kToneMapNames); ++i)
        if (name == kToneMapNames[i]) {
            out = static_cast<ToneMap>(i);
            return true;
        }
    return false;
}

} // namespace shade
