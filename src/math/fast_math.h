// Fast versions of the scalar functions the shading loops spend their time in (pow of the
// specular lobes and the spot falloff, for any exponent or by square and multiply for integer
// ones, and the sensor's sRGB encoding), written once as
// templates over a lane type F: float (the scalar shading path) or simd::f32x8 (the batch
// kernels), so both paths evaluate the very same polynomial. Plain arithmetic and integer bit
// manipulation only (no libm, no intrinsics), so the compiler vectorises them in each clone of a
// SHADE_SIMD_KERNEL. Error bounds are in docs/theory.md#fast-math and tested in
// tests/test_fast_math.cpp against std::pow (double) over many inputs.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "math/simd.h"

namespace shade::fast {

using simd::f32x8;
using simd::i32x8;

// ---- the lane helpers the templates need, for float and for f32x8 ----------------------------

[[gnu::always_inline]] inline std::int32_t bits(float x) { return std::bit_cast<std::int32_t>(x); }
[[gnu::always_inline]] inline i32x8 bits(f32x8 x) { return reinterpret_cast<i32x8>(x); }
[[gnu::always_inline]] inline float from_bits(std::int32_t i) { return std::bit_cast<float>(i); }
[[gnu::always_inline]] inline f32x8 from_bits(i32x8 i) { return reinterpret_cast<f32x8>(i); }
[[gnu::always_inline]] inline float to_float(std::int32_t i) { return static_cast<float>(i); }
[[gnu::always_inline]] inline f32x8 to_float(i32x8 i) { return __builtin_convertvector(i, f32x8); }
// Round to the nearest integer (halves away from zero); |x| < 2^31.
[[gnu::always_inline]] inline std::int32_t round_int(float x) {
    return static_cast<std::int32_t>(x + (x >= 0 ? 0.5f : -0.5f));
}
[[gnu::always_inline]] inline i32x8 round_int(f32x8 x) {
    return __builtin_convertvector(x + simd::select(x >= 0, simd::splat(0.5f), simd::splat(-0.5f)), i32x8);
}
// x in every lane of a float, f32x4 or f32x8 (F{} + x would be an addition the compiler must
// keep, since it turns -0 into +0).
template <class F> [[gnu::always_inline]] inline F broadcast(float x) {
    if constexpr (std::is_same_v<F, simd::f32x8>) {
        return simd::splat(x);
    } else if constexpr (std::is_same_v<F, simd::f32x4>) {
        const F one{x};
        return __builtin_shufflevector(one, one, 0, 0, 0, 0);
    } else {
        static_assert(std::is_same_v<F, float>);
        return x;
    }
}
// Lane-wise choice: m is a comparison (bool for float, all bits set where true for f32x8).
[[gnu::always_inline]] inline float select(bool m, float a, float b) { return m ? a : b; }
[[gnu::always_inline]] inline std::int32_t select(bool m, std::int32_t a, std::int32_t b) { return m ? a : b; }
[[gnu::always_inline]] inline f32x8 select(i32x8 m, f32x8 a, f32x8 b) { return simd::select(m, a, b); }
[[gnu::always_inline]] inline i32x8 select(i32x8 m, i32x8 a, i32x8 b) { return simd::select(m, a, b); }
[[gnu::always_inline]] inline simd::f32x4 select(simd::i32x4 m, simd::f32x4 a, simd::f32x4 b) { return m ? a : b; }
// Whether any lane of a comparison is true.
[[gnu::always_inline]] inline bool any(bool m) { return m; }
[[gnu::always_inline]] inline bool any(i32x8 m) { return simd::any(m); }
[[gnu::always_inline]] inline float max(float a, float b) { return a > b ? a : b; }
[[gnu::always_inline]] inline f32x8 max(f32x8 a, f32x8 b) { return simd::max(a, b); }
[[gnu::always_inline]] inline float min(float a, float b) { return a < b ? a : b; }
[[gnu::always_inline]] inline f32x8 min(f32x8 a, f32x8 b) { return simd::min(a, b); }

// ---- the functions ----------------------------------------------------------------------------

/// log2(x) for finite x > 0 (denormals included): x = m 2^e with m in [sqrt(1/2), sqrt(2)),
/// ln m = 2 atanh(s) = 2 (s + s^3/3 + ... + s^11/11), s = (m - 1) / (m + 1), |s| <= 0.1716 (the
/// series' remainder is below 2e-10 relative). x <= 0, inf and NaN give unspecified values.
template <class F> [[gnu::always_inline]] inline F log2(F x) {
    const auto tiny = x < 1.17549435e-38f; // denormal: scale into the normal range first
    const bool any_tiny = any(tiny);
    if (any_tiny) x = select(tiny, x * 16777216.0f, x); // 2^24
    const auto i = bits(x);
    const auto e = (i - 0x3f3504f3) >> 23; // exponent with the mantissa in [sqrt(1/2), sqrt(2))
    const F m = from_bits(i - (e << 23));
    const F s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
    const F series = 1.0f + s2 * (1.0f / 3 + s2 * (1.0f / 5 + s2 * (1.0f / 7 + s2 * (1.0f / 9 + s2 * (1.0f / 11)))));
    const F whole = any_tiny ? to_float(e) - select(tiny, F{} + 24.0f, F{}) : to_float(e);
    return whole + s * series * 2.88539008f; // 2 / ln 2
}

/// 2^t: t = k + r with k the nearest integer and |r| <= 1/2, 2^r by its Taylor series
/// sum (r ln 2)^j / j! to j = 7 (remainder below 4e-9 relative), 2^k added to the exponent.
/// t < -126 gives 0 (the result would be denormal: absolute error below 2^-126); t > 127 gives
/// infinity; NaN gives unspecified values.
template <class F> [[gnu::always_inline]] inline F exp2(F t) {
    const auto under = t<-126.0f, over = t> 127.0f;
    t = min(max(t, F{} - 126.0f), F{} + 127.0f);
    const auto k = round_int(t);
    const F r = (t - to_float(k)) * 0.693147181f; // ln 2
    const F p =
        1.0f +
        r * (1.0f + r * (1.0f / 2 +
                         r * (1.0f / 6 + r * (1.0f / 24 + r * (1.0f / 120 + r * (1.0f / 720 + r * (1.0f / 5040)))))));
    const F y = from_bits(bits(p) + (k << 23));
    return select(under, F{}, select(over, F{} + INFINITY, y));
}

/// x^y for finite x >= 0 and finite y >= 0 (the bases and exponents of shading: cosines and
/// shininess or spot exponents), as exp2(y log2 x) with 0^0 = 1, 0^y = 0 and x^0 = 1 exactly.
/// Relative error below 3e-7 (1 + |y log2 x|) where the result is >= 2^-126; results below that
/// may be 0 (docs/theory.md#fast-math). Negative x or y give unspecified values.
template <class F> [[gnu::always_inline]] inline F pow(F x, F y) {
    const F r = exp2(y * log2(x)); // log2(0) is finite (-151) and unused
    return select(x > 0.0f, r, select(y == 0.0f, F{} + 1.0f, F{}));
}

/// x^n for finite x >= 0 and an integer exponent n <= kMaxSquaringExponent (x^0 = 1), by square and
/// multiply (at most 2 log2 n products: the shininess and spot exponents of shading are mostly
/// integers, and this is a few multiplications where exp2(n log2 x) is some sixty operations).
/// Relative error at most (n - 1) 2^-24 (each product rounds once and squaring doubles the error
/// so far), where the result is a normal float: below 1.6e-5 (docs/theory.md#fast-math).
inline constexpr unsigned kMaxSquaringExponent = 256;
template <class F> [[gnu::always_inline]] inline F pow_int(F x, unsigned n) {
    if (n == 0) return F{} + 1.0f;
    F r = x;
    while (!(n & 1)) r = r * r, n >>= 1; // x^(2^k), the lowest set bit of n
    F base = r;
    for (n >>= 1; n; n >>= 1) {
        base = base * base;
        if (n & 1) r = r * base;
    }
    return r;
}

/// The sRGB encoding (IEC 61966-2-1): 12.92 x up to 0.0031308, 1.055 x^(1/2.4) - 0.055 above,
/// with the pow above; the input is clamped to [0, 1] and NaN gives 0, as shade::srgb_encode.
/// Absolute error below 2e-6 (an eighth of a 16-bit step; docs/theory.md#fast-math).
template <class F> [[gnu::always_inline]] inline F srgb_encode(F x) {
    x = min(max(x, F{}), F{} + 1.0f); // max first: NaN > 0 is false, so NaN becomes 0
    const F curve = 1.055f * pow(x, F{} + 1.0f / 2.4f) - 0.055f;
    return select(x <= 0.0031308f, 12.92f * x, select(x >= 1.0f, F{} + 1.0f, curve));
}

} // namespace shade::fast
