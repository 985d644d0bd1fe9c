// The fast scalar functions (src/math/fast_math.h) against the C library in double precision,
// over many inputs: each stays within the error bound docs/theory.md#fast-math states, and the
// eight-lane version computes the same values as the scalar one.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "math/fast_math.h"
#include "math/lanes.h"

namespace shade {
namespace {

// Bases as shading sees them (cosines in [0, 1], many just below 1, a few denormal) and some above 1.
float random_base(std::mt19937& g, int i) {
    std::uniform_real_distribution<float> u(0, 1);
    switch (i % 5) {
    case 0:
        return 1.0f - std::ldexp(u(g), -std::uniform_int_distribution<int>(1, 24)(g)); // near 1
    case 1:
        return std::ldexp(0.5f + 0.5f * u(g), -std::uniform_int_distribution<int>(0, 148)(g)); // down to denormals
    case 2:
        return 1.0f + 7.0f * u(g);
    default:
        return u(g);
    }
}
float random_exponent(std::mt19937& g, int i) {
    std::uniform_real_distribution<float> u(0, 1);
    return i % 2 ? 4.0f * u(g) : std::exp2(-4.0f + 17.0f * u(g)); // shininess and spot exponents up to 8192
}

TEST(FastMath, PowWithinItsDocumentedBound) {
    std::mt19937 g(9);
    int checked = 0;
    for (int i = 0; i < 2000000; ++i) {
        const float x = random_base(g, i), y = random_exponent(g, i);
        const double exact = std::pow(static_cast<double>(x), static_cast<double>(y));
        const float f = fast::pow(x, y);
        if (exact < 0x1p-126) {
            ASSERT_GE(f, 0.0f) << x << "^" << y;
            ASSERT_LE(f, 0x1p-126f) << x << "^" << y;
            continue;
        }
        if (exact > 0x1p127) continue; // beyond the documented range
        const double t = std::abs(static_cast<double>(y) * std::log2(static_cast<double>(x)));
        ASSERT_LE(std::abs(f - exact), 3e-7 * (1 + t) * exact) << x << "^" << y;
        ++checked;
    }
    EXPECT_GT(checked, 1500000);
}

TEST(FastMath, PowSpecialValuesAreExact) {
    for (float y : {0.0f, 0.5f, 1.0f, 32.0f, 1000.0f}) {
        EXPECT_EQ(fast::pow(1.0f, y), 1.0f) << y;
        EXPECT_EQ(fast::pow(0.37f, 0.0f), 1.0f);
        EXPECT_EQ(fast::pow(0.0f, y), y == 0 ? 1.0f : 0.0f) << y; // as std::pow: 0^0 = 1
    }
    EXPECT_EQ(fast::pow(0.5f, 2.0f), 0.25f);
    EXPECT_EQ(fast::pow(0.25f, 0.5f), 0.5f);
}

TEST(FastMath, PowIntWithinItsDocumentedBound) {
    // Square and multiply for the integer exponents of shading, against pow in double: relative
    // error at most (n - 1) 2^-24 where the result is a normal float, over [0, 1] (cosines), close
    // below 1 (the peak of a lobe) and just above 1; eight lanes give the scalar bits.
    std::mt19937 g(11);
    std::uniform_real_distribution<float> u(0, 1);
    for (unsigned n = 1; n <= fast::kMaxSquaringExponent; ++n) {
        for (int i = 0; i < 20000; ++i) {
            float x = u(g);
            if (i % 3 == 1) x = 1 - std::ldexp(u(g), -std::uniform_int_distribution<int>(1, 20)(g));
            if (i % 5 == 2) x = 1 + std::ldexp(u(g), -12);
            const double exact = std::pow(static_cast<double>(x), static_cast<double>(n));
            if (exact < std::numeric_limits<float>::min()) continue;
            ASSERT_LE(std::abs(fast::pow_int(x, n) - exact), (n - 1) * std::ldexp(exact, -24)) << x << "^" << n;
        }
        simd::f32x8 x;
        for (int k = 0; k < simd::kLanes; ++k) x[k] = u(g);
        const simd::f32x8 p = fast::pow_int(x, n);
        for (int k = 0; k < simd::kLanes; ++k)
            ASSERT_EQ(std::bit_cast<std::uint32_t>(p[k]), std::bit_cast<std::uint32_t>(fast::pow_int(x[k], n)));
    }
    EXPECT_EQ(fast::pow_int(0.0f, 40), 0.0f);
    EXPECT_EQ(fast::pow_int(0.5f, 3), 0.125f);
}

// kernel::normalize on eight lanes, compiled like the library's kernels (one clone per ISA:
// AVX-512, AVX2 and baseline, picked for this CPU), for the test below.
SHADE_SIMD_KERNEL void normalize_lanes(const float* x, const float* y, const float* z, float* out) {
    const kernel::V3<simd::f32x8> n =
        kernel::normalize(kernel::V3<simd::f32x8>{simd::load(x), simd::load(y), simd::load(z)});
    simd::store(out, n.x);
    simd::store(out + simd::kLanes, n.y);
    simd::store(out + 2 * simd::kLanes, n.z);
}

TEST(FastMath, NormalisationInLanesIsShadeNormalizeBitForBit) {
    // Both math modes normalise with the square root and a division (lighting_kernel.h): in a
    // kernel's clone (vsqrtps, vdivps where the CPU has them) every lane must give
    // shade::normalize's bits, for lengths over every binade, denormal and zero vectors included.
    std::mt19937 g(3);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int i = 0; i < 100000; ++i) {
        alignas(32) float x[8], y[8], z[8], out[24];
        for (int k = 0; k < simd::kLanes; ++k) {
            const int e = std::uniform_int_distribution<int>(-140, 60)(g);
            x[k] = std::ldexp(u(g), e), y[k] = std::ldexp(u(g), e), z[k] = std::ldexp(u(g), e);
        }
        if (i == 0) x[0] = y[0] = z[0] = 0, x[1] = std::numeric_limits<float>::denorm_min(), y[1] = z[1] = 0;
        normalize_lanes(x, y, z, out);
        for (int k = 0; k < simd::kLanes; ++k) {
            const Vec3 want = normalize(Vec3{x[k], y[k], z[k]});
            ASSERT_EQ(std::bit_cast<std::uint32_t>(out[k]), std::bit_cast<std::uint32_t>(want.x)) << x[k];
            ASSERT_EQ(std::bit_cast<std::uint32_t>(out[8 + k]), std::bit_cast<std::uint32_t>(want.y)) << y[k];
            ASSERT_EQ(std::bit_cast<std::uint32_t>(out[16 + k]), std::bit_cast<std::uint32_t>(want.z)) << z[k];
        }
    }
}

TEST(FastMath, SrgbEncodeWithinItsDocumentedBound) {
    // Against the standard's formula in double precision, over [0, 1] and its special inputs.
    const auto exact = [](double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055; };
    std::mt19937 g(7);
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < 2000000; ++i) {
        const float x = i % 2 ? u(g) : std::ldexp(u(g), -std::uniform_int_distribution<int>(0, 12)(g));
        ASSERT_LE(std::abs(fast::srgb_encode(x) - exact(x)), 2e-6) << x;
    }
    EXPECT_EQ(fast::srgb_encode(0.0f), 0.0f);
    EXPECT_EQ(fast::srgb_encode(1.0f), 1.0f);
    EXPECT_EQ(fast::srgb_encode(7.0f), 1.0f);
    EXPECT_EQ(fast::srgb_encode(-1.0f), 0.0f);
    EXPECT_EQ(fast::srgb_encode(NAN), 0.0f);
    EXPECT_NEAR(fast::srgb_encode(0.5f), 0.735357f, 2e-6f);
}

TEST(FastMath, EightLanesComputeTheScalarValues) {
    std::mt19937 g(5);
    for (int i = 0; i < 10000; ++i) {
        simd::f32x8 x, y;
        for (int k = 0; k < simd::kLanes; ++k) {
            x[k] = std::min(random_base(g, i + k), 1.0f);
            y[k] = random_exponent(g, i + k);
        }
        const simd::f32x8 p = fast::pow(x, y);
        for (int k = 0; k < simd::kLanes; ++k) {
            // The same operations in the same order; only the compiler's contraction into FMA may differ.
            EXPECT_NEAR(p[k], fast::pow(x[k], y[k]), 1e-6f * fast::pow(x[k], y[k]) + 1e-37f);
        }
    }
}

} // namespace
} // namespace shade
