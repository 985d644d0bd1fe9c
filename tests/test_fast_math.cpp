// The fast scalar functions (src/math/fast_math.h) against the C library in double precision,
// over many inputs: each stays within the error bound docs/theory.md#fast-math states, and the
// eight-lane version computes the same values as the scalar one.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "math/fast_math.h"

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

TEST(FastMath, RsqrtWithinItsDocumentedBound) {
    std::mt19937 g(3);
    std::uniform_real_distribution<float> u(1, 4);
    for (int i = 0; i < 2000000; ++i) {
        // Every binade, the denormals included (down to 2^-149).
        const float x = std::ldexp(u(g), std::uniform_int_distribution<int>(-150, 126)(g));
        if (!(x > 0)) continue;
        const double exact = 1 / std::sqrt(static_cast<double>(x));
        ASSERT_LE(std::abs(fast::rsqrt(x) - exact), 2e-7 * exact) << x;
    }
    for (const float x : {std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min(),
                          std::numeric_limits<float>::max()}) {
        const double exact = 1 / std::sqrt(static_cast<double>(x));
        EXPECT_LE(std::abs(fast::rsqrt(x) - exact), 2e-7 * exact) << x;
    }
    EXPECT_EQ(fast::rsqrt(INFINITY), 0.0f);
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
        simd::f32x8 x, y, r;
        for (int k = 0; k < simd::kLanes; ++k) {
            x[k] = std::min(random_base(g, i + k), 1.0f);
            y[k] = random_exponent(g, i + k);
            r[k] = x[k] * 3 + 1e-30f;
        }
        const simd::f32x8 p = fast::pow(x, y), q = fast::rsqrt(r);
        for (int k = 0; k < simd::kLanes; ++k) {
            // The same operations in the same order; only the compiler's contraction into FMA may differ.
            EXPECT_NEAR(p[k], fast::pow(x[k], y[k]), 1e-6f * fast::pow(x[k], y[k]) + 1e-37f);
            EXPECT_NEAR(q[k], fast::rsqrt(r[k]), 1e-6f * fast::rsqrt(r[k]));
        }
    }
}

} // namespace
} // namespace shade
