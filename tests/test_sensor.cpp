// The sensor: sRGB transfer (IEC 61966-2-1), tone curves and 8-bit quantisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "shade/image.h"

#include "math/fast_math.h"

using namespace shade;

TEST(Srgb, KnownValues) {
    EXPECT_EQ(srgb_encode(0), 0.0f);
    EXPECT_EQ(srgb_encode(1), 1.0f);
    EXPECT_NEAR(srgb_encode(0.5f), 0.735357f, 1e-5f);
    EXPECT_NEAR(srgb_encode(0.0031308f), 0.040449936f, 1e-6f); // the two pieces meet
    EXPECT_NEAR(srgb_encode(0.001f), 0.01292f, 1e-7f);         // linear toe
    EXPECT_NEAR(srgb_decode(0.735357f), 0.5f, 1e-5f);
    EXPECT_EQ(srgb_encode(NAN), 0.0f);
    EXPECT_EQ(srgb_encode(-1), 0.0f);
    EXPECT_EQ(srgb_encode(7), 1.0f);
}

TEST(Srgb, RoundTrip) {
    for (int i = 0; i <= 1000; ++i) {
        const float x = i / 1000.0f;
        EXPECT_NEAR(srgb_decode(srgb_encode(x)), x, 2e-6f);
    }
}

namespace {
float curve(ToneMap t, float x, float white = INFINITY) {
    SensorSettings s;
    s.tonemap = t;
    s.white = white;
    return tonemap(s, {x, x, x}).x;
}
} // namespace

TEST(ToneMap, Curves) {
    EXPECT_EQ(curve(ToneMap::clamp, 0.3f), 0.3f);
    EXPECT_EQ(curve(ToneMap::clamp, 3.0f), 1.0f);
    EXPECT_FLOAT_EQ(curve(ToneMap::reinhard, 1.0f), 0.5f);
    EXPECT_FLOAT_EQ(curve(ToneMap::reinhard, 3.0f), 0.75f);
    EXPECT_EQ(curve(ToneMap::reinhard, INFINITY), 1.0f);
    // Reinhard with a white point w: x (1 + x / w^2) / (1 + x), exactly 1 at x = w.
    EXPECT_FLOAT_EQ(curve(ToneMap::reinhard, 4.0f, 4.0f), 1.0f);
    EXPECT_FLOAT_EQ(curve(ToneMap::reinhard, 1.0f, 4.0f), (1 + 1 / 16.0f) / 2);
    // Narkowicz's fit at x = 1 (input scaled by 0.6): 0.6(2.51*0.6+0.03)/(0.6(2.43*0.6+0.59)+0.14)
    const float y = 0.6f;
    EXPECT_NEAR(curve(ToneMap::aces, 1.0f), y * (2.51f * y + 0.03f) / (y * (2.43f * y + 0.59f) + 0.14f), 1e-6f);
    EXPECT_EQ(curve(ToneMap::aces, 1e9f), 1.0f);
    // Khronos PBR Neutral: below 0.76 only the 0.04 black-point offset; 2.0 grey compresses to
    // 1 - 0.24^2 / (1.96 + 0.24 - 0.76) = 0.96.
    EXPECT_NEAR(curve(ToneMap::neutral, 0.5f), 0.46f, 1e-6f);
    EXPECT_NEAR(curve(ToneMap::neutral, 0.05f), 0.05f - (0.05f - 6.25f * 0.05f * 0.05f), 1e-7f);
    EXPECT_NEAR(curve(ToneMap::neutral, 2.0f), 0.96f, 1e-5f);
    // AgX: black stays near black, mid grey 0.18 lands near the middle of the display range.
    EXPECT_LT(curve(ToneMap::agx, 0.0f), 1e-3f);
    EXPECT_GT(srgb_encode(curve(ToneMap::agx, 0.18f)), 0.4f);
    EXPECT_LT(srgb_encode(curve(ToneMap::agx, 0.18f)), 0.6f);
    EXPECT_GT(curve(ToneMap::agx, 1e4f), 0.95f);
    for (auto t : {ToneMap::clamp, ToneMap::reinhard, ToneMap::aces, ToneMap::agx, ToneMap::neutral}) {
        EXPECT_LT(curve(t, NAN), 1e-3f);
        EXPECT_LT(curve(t, -2.0f), 1e-3f);
        float prev = -1; // monotonic, within [0, 1]
        for (int i = 0; i < 400; ++i) {
            const float v = curve(t, i * 0.05f);
            EXPECT_GE(v, prev - 1e-6f) << static_cast<int>(t) << " at " << i * 0.05f;
            EXPECT_LE(v, 1.0f);
            prev = v;
        }
    }
}

TEST(ToneMap, NeutralAndAgxKeepGreyGrey) {
    SensorSettings s;
    for (auto t : {ToneMap::agx, ToneMap::neutral}) {
        s.tonemap = t;
        const Rgb g = tonemap(s, {0.7f, 0.7f, 0.7f});
        EXPECT_NEAR(g.x, g.y, 1e-3f); // the AgX fit's matrices are white-balanced to about 2e-4
        EXPECT_NEAR(g.y, g.z, 1e-3f);
    }
}

TEST(Develop, ExposureToneMapAndRounding) {
    Film f(3, 1);
    f.at(0, 0) = {0.25f, 0.5f, 1.0f};
    f.at(1, 0) = {2.0f, 0.0f, NAN};
    f.at(2, 0) = {0.001f, 0.0f, 0.0f};
    SensorSettings s;
    s.exposure = 1; // +1 EV doubles radiance
    const std::vector<std::uint8_t> px = quantize8(develop(f, s), false);
    EXPECT_EQ(px[0], static_cast<std::uint8_t>(std::lround(srgb_encode(0.5f) * 255)));
    EXPECT_EQ(px[1], 255);
    EXPECT_EQ(px[2], 255);
    EXPECT_EQ(px[3], 255);
    EXPECT_EQ(px[4], 0);
    EXPECT_EQ(px[5], 0); // NaN is black
    EXPECT_EQ(px[6], static_cast<std::uint8_t>(std::lround(0.002f * 12.92f * 255)));
    const std::vector<std::uint16_t> px16 = quantize16(develop(f, s), false);
    EXPECT_EQ(px16[0], static_cast<std::uint16_t>(std::lround(srgb_encode(0.5f) * 65535)));
}

TEST(Develop, StraightAlphaFromCoverage) {
    Film f(1, 1);
    f.pixels[0] = {0.25f, 0.25f, 0.25f}; // premultiplied by a coverage of 0.5
    f.alpha = {0.5f};
    const DisplayImage d = develop(f, {});
    ASSERT_TRUE(d.has_alpha);
    EXPECT_NEAR(d.values[0], srgb_encode(0.5f), 1e-6f);
    EXPECT_EQ(d.values[3], 0.5f);
}

TEST(Dither, UnbiasedAndDeterministic) {
    DisplayImage img;
    img.width = 256;
    img.height = 64;
    const float v = 100.3f / 255; // between two steps
    img.values.assign(static_cast<std::size_t>(img.width) * img.height * 3, v);
    const auto q = quantize8(img, true);
    double mean = 0;
    int distinct_low = 0;
    for (auto b : q) mean += b, distinct_low += b == 100;
    mean /= static_cast<double>(q.size());
    EXPECT_NEAR(mean, 100.3, 0.05); // the average keeps the sub-step value
    EXPECT_GT(distinct_low, 1000);
    EXPECT_EQ(q, quantize8(img, true)); // same image, same bytes
    const auto plain = quantize8(img, false);
    for (auto b : plain) EXPECT_EQ(b, 100);
    img.values.assign(img.values.size(), 1.0f); // white stays white, black stays black
    for (auto b : quantize8(img, true)) EXPECT_EQ(b, 255);
    img.values.assign(img.values.size(), 0.0f);
    for (auto b : quantize8(img, true)) EXPECT_EQ(b, 0);
}

// The arithmetic curves are their formulas, value for value (the clamp, Reinhard with and without
// a white point, Narkowicz's ACES fit), NaN and negatives as 0 and infinity included.
TEST(ToneMap, ArithmeticCurvesAreTheirFormulas) {
    std::vector<float> xs = {0, 1e-30f, 1e-6f, 0.18f, 0.5f, 1, 1.0000001f, 3, 1e3f, 1e19f, 1e30f, 3e38f, INFINITY};
    std::mt19937 g(5);
    for (int i = 0; i < 2000; ++i) xs.push_back(std::exp2(std::uniform_real_distribution<float>(-20, 20)(g)));
    const auto narkowicz = [](float x) {
        const float y = x * 0.6f;
        return std::clamp(y * (2.51f * y + 0.03f) / (y * (2.43f * y + 0.59f) + 0.14f), 0.0f, 1.0f);
    };
    for (const float white : {INFINITY, 4.0f})
        for (const float x : xs) {
            const float inv_w2 = std::isinf(white) ? 0.0f : 1 / (white * white);
            const float reinhard = std::isinf(x) ? 1.0f : std::min(1.0f, x * (1 + x * inv_w2) / (1 + x));
            EXPECT_EQ(curve(ToneMap::reinhard, x, white), reinhard) << x;
            EXPECT_EQ(curve(ToneMap::reinhard, -x, white), 0.0f);
        }
    for (const float x : xs) {
        EXPECT_EQ(curve(ToneMap::clamp, x), std::min(x, 1.0f)) << x;
        const float aces = curve(ToneMap::aces, x), expect = narkowicz(x);
        EXPECT_TRUE(aces == expect || (std::isnan(aces) && std::isnan(expect))) << x;
    }
    EXPECT_EQ(curve(ToneMap::aces, NAN), 0.0f);
}

namespace {
// A film of every kind of value: ordinary, dark, bright, negative, NaN, infinite; coverage in and
// out of [0, 1], zero and NaN included. 37 x 5: runs of eight pixels and a tail; 131 x 127: more
// than one run per thread (16384 pixels), each with a tail.
Film awkward_film(int w = 37, int h = 5) {
    Film f(w, h);
    f.alpha.resize(f.pixels.size());
    std::mt19937 g(11);
    std::uniform_real_distribution<float> u(0, 1);
    const float odd[] = {-1, NAN, INFINITY, 1e30f, 0, 1e-8f};
    for (std::size_t i = 0; i < f.pixels.size(); ++i) {
        for (int k = 0; k < 3; ++k) f.pixels[i][k] = i % 7 == 3 ? odd[(i + k) % 6] : std::exp2(16 * u(g) - 10) * u(g);
        f.alpha[i] = i % 5 == 1 ? 0.0f : i % 11 == 4 ? NAN : 1.4f * u(g) - 0.2f;
    }
    return f;
}
} // namespace

// develop runs eight pixels at a time; each value is the one a pixel alone gets through
// `tonemap` and the sRGB encoding, bit for bit.
TEST(Develop, EightWideIsOnePixelAtATime) {
    for (const Film& f : {awkward_film(), awkward_film(131, 127)})
        for (auto t : {ToneMap::clamp, ToneMap::reinhard, ToneMap::aces, ToneMap::agx, ToneMap::neutral})
            for (const bool alpha : {false, true}) {
                SensorSettings s;
                s.tonemap = t;
                s.exposure = 0.75f;
                s.white = 3;
                const DisplayImage d = develop(f, s, alpha);
                const int ch = alpha ? 4 : 3;
                ASSERT_EQ(d.values.size(), f.pixels.size() * ch);
                for (std::size_t i = 0; i < f.pixels.size(); ++i) {
                    Rgb c = f.pixels[i];
                    const float a = f.alpha[i] > 0 ? std::min(f.alpha[i], 1.0f) : 0.0f; // NaN: none
                    if (alpha) c = a > 0 ? c / a : Rgb{0, 0, 0};
                    const Rgb e = tonemap(s, c * std::exp2(s.exposure));
                    for (int k = 0; k < 3; ++k)
                        ASSERT_EQ(d.values[ch * i + k], fast::srgb_encode(e[k]))
                            << "tone map " << static_cast<int>(t) << " pixel " << i << " channel " << k;
                    if (alpha) ASSERT_EQ(d.values[ch * i + 3], a);
                }
            }
}

// develop8 is quantize8 of develop, byte for byte, dither included.
TEST(Develop, EightBitsInOnePassAreQuantize8OfDevelop) {
    const Film f = awkward_film(131, 127);
    Film opaque = f;
    opaque.alpha.clear();
    for (auto t : {ToneMap::clamp, ToneMap::reinhard, ToneMap::aces, ToneMap::agx, ToneMap::neutral})
        for (const bool dither : {false, true})
            for (const bool alpha : {false, true}) {
                SensorSettings s;
                s.tonemap = t;
                s.dither = dither;
                s.exposure = -0.5f;
                EXPECT_EQ(develop8(f, s, alpha), quantize8(develop(f, s, alpha), dither));
                EXPECT_EQ(develop8(opaque, s, alpha), quantize8(develop(opaque, s, alpha), dither));
            }
    EXPECT_EQ(develop8(f, {}, true).size(), f.pixels.size() * 4);
    EXPECT_EQ(develop8(f, {}, false).size(), f.pixels.size() * 3);
}
