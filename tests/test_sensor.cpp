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

TEST(ToneMap, Curves) {
    EXPECT_EQ(tonemap(ToneMap::clamp, 0.3f), 0.3f);
    EXPECT_EQ(tonemap(ToneMap::clamp, 3.0f), 1.0f);
    EXPECT_FLOAT_EQ(tonemap(ToneMap::reinhard, 1.0f), 0.5f);
    EXPECT_FLOAT_EQ(tonemap(ToneMap::reinhard, 3.0f), 0.75f);
    EXPECT_EQ(tonemap(ToneMap::reinhard, INFINITY), 1.0f);
    // Narkowicz's fit at x = 1 (input scaled by 0.6): 0.6(2.51*0.6+0.03)/(0.6(2.43*0.6+0.59)+0.14)
    const float y = 0.6f;
    EXPECT_NEAR(tonemap(ToneMap::aces, 1.0f), y * (2.51f * y + 0.03f) / (y * (2.43f * y + 0.59f) + 0.14f), 1e-6f);
    EXPECT_EQ(tonemap(ToneMap::aces, 1e9f), 1.0f);
    for (auto t : {ToneMap::clamp, ToneMap::reinhard, ToneMap::aces}) {
        EXPECT_EQ(tonemap(t, NAN), 0.0f);
        EXPECT_EQ(tonemap(t, -2.0f), 0.0f);
        float prev = 0; // monotonic
        for (int i = 0; i < 200; ++i) {
            const float v = tonemap(t, i * 0.05f);
            EXPECT_GE(v, prev);
            prev = v;
        }
    }
}

TEST(Develop, ExposureToneMapAndRounding) {
    Film f(3, 1);
    f.at(0, 0) = {0.25f, 0.5f, 1.0f};
    f.at(1, 0) = {2.0f, 0.0f, NAN};
    f.at(2, 0) = {0.001f, 0.0f, 0.0f};
    const Image8 img = develop(f, {1.0f, ToneMap::clamp}); // +1 EV doubles radiance
    EXPECT_EQ(img.rgb[0], static_cast<std::uint8_t>(std::lround(srgb_encode(0.5f) * 255)));
    EXPECT_EQ(img.rgb[1], 255);
    EXPECT_EQ(img.rgb[2], 255);
    EXPECT_EQ(img.rgb[3], 255);
    EXPECT_EQ(img.rgb[4], 0);
    EXPECT_EQ(img.rgb[5], 0); // NaN is black
    EXPECT_EQ(img.rgb[6], static_cast<std::uint8_t>(std::lround(0.002f * 12.92f * 255)));
}
