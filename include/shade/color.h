// Colour in shade: linear RGB radiance with Rec.709/sRGB primaries, stored as a Vec3 so the
// lecture's component-wise "⊗" is plain multiplication. Values may exceed 1 (radiance is not a
// display value); only the sensor (image module) maps them to a display. The sRGB transfer
// functions here are the exact piecewise IEC 61966-2-1 curves (docs/theory.md#srgb).
#pragma once

#include "shade/math.h"

namespace shade {

/// Linear RGB radiance (Rec.709 primaries). Unbounded, non-negative in valid scenes.
using Rgb = Vec3;

/// Relative luminance Y of a linear Rec.709 colour (ITU-R BT.709 weights).
constexpr float luminance(Rgb c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

/// Exact sRGB encoding (linear [0,1] -> encoded [0,1]); input is clamped to [0,1], NaN gives 0.
inline float srgb_encode(float linear) {
    if (!(linear > 0.0f)) return 0.0f;
    if (linear >= 1.0f) return 1.0f;
    return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

/// Exact sRGB decoding (encoded [0,1] -> linear [0,1]); input is clamped to [0,1], NaN gives 0.
inline float srgb_decode(float encoded) {
    if (!(encoded > 0.0f)) return 0.0f;
    if (encoded >= 1.0f) return 1.0f;
    return encoded <= 0.04045f ? encoded / 12.92f : std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

} // namespace shade
