// The sensor: exposure, tone curves, the sRGB encoding and quantisation with dither. Films
// stay linear; this is the only place where radiance becomes a display value.
#include <cmath>
#include <cstring>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "shade/image.h"

#include "math/fast_math.h"
#include "math/simd.h"

namespace shade {

namespace {

using fast::broadcast;
using fast::select;
using simd::f32x8;

// The curves that are arithmetic alone, written once for one value (F = float) or eight
// (simd::f32x8) with the same operations in the same order, so that the two agree bit for bit
// (this build contracts no multiply-add): the eight-wide one develops films, the one-wide one is
// `tonemap` and the tails of rows. Each mirrors the std:: function it replaced, NaN included.
template <class F> [[gnu::always_inline]] inline F clamp_like_std(F v, float lo, float hi) { // std::clamp
    return select(v < lo, broadcast<F>(lo), select(hi < v, broadcast<F>(hi), v));
}
// v, with negatives and NaN as 0: the tone curves' input.
template <class F> [[gnu::always_inline]] inline F positive_or_zero(F v) {
    return select(v > 0.0f, v, broadcast<F>(0));
}
// v clamped to [0, 1], NaN as 0: a coverage, or a display value before quantisation.
template <class F> [[gnu::always_inline]] inline F clamp01(F v) {
    return select(v > 0.0f, select(v < 1.0f, v, broadcast<F>(1)), broadcast<F>(0));
}
template <class F> [[gnu::always_inline]] inline F curve_narkowicz(F x) {
    // Narkowicz 2015; his input scale of 0.6 matches the ACES reference at mid-grey.
    const F y = x * 0.6f;
    return clamp_like_std(y * (2.51f * y + 0.03f) / (y * (2.43f * y + 0.59f) + 0.14f), 0.0f, 1.0f);
}
// x / (1 + x), with x (1 + x / w^2) on top for a finite white point w; 1 at infinity.
template <class F> [[gnu::always_inline]] inline F curve_reinhard(F x, float inv_w2) {
    const F y = x * (1 + x * inv_w2) / (1 + x);
    return select(x == INFINITY, broadcast<F>(1), select(y < 1.0f, y, broadcast<F>(1))); // std::min(1, y)
}
// The clamp, Reinhard and ACES curves of exposed radiance c (negatives and NaN counting as 0).
template <class F> [[gnu::always_inline]] inline void arithmetic_curve(const SensorSettings& s, F (&c)[3]) {
    const float inv_w2 = std::isinf(s.white) ? 0.0f : 1 / (s.white * s.white);
    for (F& v : c) {
        v = positive_or_zero(v);
        if (s.tonemap == ToneMap::clamp)
            v = select(v < 1.0f, v, broadcast<F>(1)); // std::min(v, 1): v is no NaN now
        else if (s.tonemap == ToneMap::reinhard)
            v = curve_reinhard(v, inv_w2);
        else
            v = curve_narkowicz(v);
    }
}
bool is_arithmetic(ToneMap t) { return t == ToneMap::clamp || t == ToneMap::reinhard || t == ToneMap::aces; }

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

// Triangular-PDF noise in (-1, 1) from a hash of the value's index (pixel, channel), for one
// index (std::uint64_t) or eight (u64x8).
using u64x8 = std::uint64_t __attribute__((vector_size(64)));
template <class U> [[gnu::always_inline]] inline auto tpdf(U index) {
    U z = index * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    const U lo = z & 0xFFFFFF, hi = (z >> 24) & 0xFFFFFF;
    if constexpr (std::is_same_v<U, u64x8>) {
        const f32x8 a = __builtin_convertvector(__builtin_convertvector(lo, simd::i32x8), f32x8) * 0x1p-24f,
                    b = __builtin_convertvector(__builtin_convertvector(hi, simd::i32x8), f32x8) * 0x1p-24f;
        return a + b - 1;
    } else {
        const float a = static_cast<float>(lo) * 0x1p-24f, b = static_cast<float>(hi) * 0x1p-24f;
        return a + b - 1;
    }
}

// A display value quantised to 0..max (with the dither of its index), before the conversion to
// the integer type: floor(v max + 1/2 + noise), clamped; the noise only strictly inside (0, 1),
// so black and white stay exact; NaN gives 0.
template <class F, class U> [[gnu::always_inline]] inline F quantize_value(F v, U index, float max, bool dither) {
    v = clamp01(v);
    F q = v * max + 0.5f;
    if (dither) q = q + select((v > 0.0f) & (v < 1.0f), tpdf(index), broadcast<F>(0));
    if constexpr (std::is_same_v<F, f32x8>) // q > -1: truncation is the floor wherever the clamp keeps it
        return clamp_like_std(__builtin_convertvector(__builtin_convertvector(q, simd::i32x8), f32x8), 0.0f, max);
    else
        return std::clamp(std::floor(q), 0.0f, max);
}

template <class T> std::vector<T> quantize(const DisplayImage& img, float max, bool dither) {
    std::vector<T> out(img.values.size());
    // Each value depends only on its index (the dither too): any split over threads gives the same bytes.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, img.values.size(), 1 << 16), [&](const auto& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i)
            out[i] = static_cast<T>(quantize_value(img.values[i], std::uint64_t{i}, max, dither));
    });
    return out;
}

} // namespace

Rgb tonemap(const SensorSettings& s, Rgb c) {
    if (is_arithmetic(s.tonemap)) {
        float v[3] = {c.x, c.y, c.z};
        arithmetic_curve(s, v);
        return {v[0], v[1], v[2]};
    }
    for (int i = 0; i < 3; ++i) c[i] = positive_or_zero(c[i]);
    if (s.tonemap == ToneMap::agx) return curve_agx(min(c, Rgb{1e30f, 1e30f, 1e30f}));
    return min(curve_neutral(min(c, Rgb{1e30f, 1e30f, 1e30f})), Rgb{1, 1, 1});
}

namespace {

// One run of pixels through the sensor, eight at a time: straight alpha, exposure, the tone curve
// (the arithmetic ones in lanes, AgX and Neutral through `tonemap` one pixel at a time), the fast
// sRGB encoding (within 2e-6 of srgb_encode, far below a 16-bit step: theory.md#fast-math).
static_assert(sizeof(Rgb) == 3 * sizeof(float) && std::is_standard_layout_v<Rgb>,
              "develop_run reads a film row as interleaved floats");
struct DevelopRun {
    const SensorSettings* sensor;
    const Rgb* pixels;
    const float* alpha; // nullptr: opaque
    std::size_t first;  // the run's first pixel in the image (the dither's index)
    std::size_t count;
    float scale;
    float* out;         // 3 values per pixel, or 4 with alpha; or nullptr, then
    std::uint8_t* out8; // the same values quantised as quantize8 does, the sensor's dither included
};
// The pixel's colour and alpha before the curve (F: one pixel or eight).
template <class F> [[gnu::always_inline]] inline void expose(const DevelopRun& job, F (&c)[3], F& a) {
    if (job.alpha) {
        a = clamp01(a);         // NaN coverage: none
        const F inv = 1.0f / a; // (as Rgb / float: a multiplication by the reciprocal)
        for (F& v : c) v = select(a > 0.0f, v * inv, broadcast<F>(0)); // straight alpha
    }
    for (F& v : c) v = v * job.scale;
}
SHADE_SIMD_KERNEL void develop_run(const DevelopRun* job) {
    const SensorSettings& s = *job->sensor;
    const float* in = &job->pixels[0].x;
    const int ch = job->alpha ? 4 : 3;
    std::size_t i = 0;
    for (; i + simd::kLanes <= job->count; i += simd::kLanes) {
        f32x8 c[3];
        simd::deinterleave3(simd::load(in + 3 * i), simd::load(in + 3 * i + 8), simd::load(in + 3 * i + 16), c);
        f32x8 a = job->alpha ? simd::load(job->alpha + i) : f32x8{};
        expose(*job, c, a);
        if (is_arithmetic(s.tonemap)) {
            arithmetic_curve(s, c);
        } else {
            for (int l = 0; l < simd::kLanes; ++l) {
                const Rgb t = tonemap(s, {c[0][l], c[1][l], c[2][l]});
                c[0][l] = t.x, c[1][l] = t.y, c[2][l] = t.z;
            }
        }
        for (f32x8& v : c) v = fast::srgb_encode(v);
        f32x8 v[4] = {c[0], c[1], c[2], a};
        if (job->out8) {
            const u64x8 lane = {0, 1, 2, 3, 4, 5, 6, 7};
            const u64x8 index = (job->first + i + lane) * static_cast<std::uint64_t>(ch);
            for (int k = 0; k < ch; ++k)
                v[k] = quantize_value(v[k], index + static_cast<std::uint64_t>(k), 255.0f, s.dither);
        }
        if (!job->alpha) { // interleaved: r0 g0 b0 r1 g1 b1 r2 g2 | b2 r3 g3 b3 r4 g4 b4 r5 | g5 b5 r6 g6 b6 r7 g7 b7
            f32x8 rgb[3];
            simd::interleave3(v[0], v[1], v[2], rgb);
            for (int k = 0; k < 3; ++k)
                if (job->out8) {
                    using u8x8 = std::uint8_t __attribute__((vector_size(8)));
                    const u8x8 bytes = __builtin_convertvector(__builtin_convertvector(rgb[k], simd::i32x8), u8x8);
                    std::memcpy(job->out8 + 3 * i + 8 * k, &bytes, sizeof bytes);
                } else {
                    simd::store(job->out + 3 * i + 8 * k, rgb[k]);
                }
        } else {
            for (int l = 0; l < simd::kLanes; ++l)
                for (int k = 0; k < 4; ++k)
                    if (job->out8)
                        job->out8[4 * (i + l) + k] = static_cast<std::uint8_t>(v[k][l]);
                    else
                        job->out[4 * (i + l) + k] = v[k][l];
        }
    }
    for (; i < job->count; ++i) {
        float c[3] = {job->pixels[i].x, job->pixels[i].y, job->pixels[i].z};
        float a = job->alpha ? job->alpha[i] : 0.0f;
        expose(*job, c, a);
        const Rgb t = tonemap(s, {c[0], c[1], c[2]});
        const float v[4] = {fast::srgb_encode(t.x), fast::srgb_encode(t.y), fast::srgb_encode(t.z), a};
        const std::uint64_t index = (job->first + i) * static_cast<std::uint64_t>(ch);
        for (int k = 0; k < ch; ++k)
            if (job->out8)
                job->out8[ch * i + k] = static_cast<std::uint8_t>(quantize_value(v[k], index + k, 255.0f, s.dither));
            else
                job->out[ch * i + k] = v[k];
    }
}

// The film's pixels through develop_run, split over threads (per pixel and independent: large
// pictures, docs/performance.md#writing-png); out or out8 hold `channels` values per pixel.
void develop_film(const Film& film, const SensorSettings& s, bool alpha, float* out, std::uint8_t* out8) {
    const std::size_t ch = alpha ? 4 : 3;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, film.pixels.size(), 1 << 14), [&](const auto& r) {
        const DevelopRun job{&s,
                             film.pixels.data() + r.begin(),
                             alpha ? film.alpha.data() + r.begin() : nullptr,
                             r.begin(),
                             r.size(),
                             std::exp2(s.exposure),
                             out ? out + ch * r.begin() : nullptr,
                             out8 ? out8 + ch * r.begin() : nullptr};
        develop_run(&job);
    });
}
} // namespace

DisplayImage develop(const Film& film, const SensorSettings& s, bool alpha) {
    DisplayImage img;
    img.width = film.width;
    img.height = film.height;
    img.has_alpha = alpha && !film.alpha.empty();
    img.values.resize(film.pixels.size() * img.channels());
    develop_film(film, s, img.has_alpha, img.values.data(), nullptr);
    return img;
}

std::vector<std::uint8_t> develop8(const Film& film, const SensorSettings& s, bool alpha) {
    alpha = alpha && !film.alpha.empty();
    std::vector<std::uint8_t> out(film.pixels.size() * (alpha ? 4 : 3));
    develop_film(film, s, alpha, nullptr, out.data());
    return out;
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
