// The sensor: sRGB transfer (IEC 61966-2-1), tone curves and 8-bit quantisation.
#include <gtest/gtest.h>

#include "shade/image.h"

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
