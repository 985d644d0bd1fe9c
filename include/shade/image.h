// The film and the sensor. Renderers write a linear HDR `Film` (radiance per pixel, no
// clamping); the sensor turns it into display values: exposure in EV, a tone-mapping curve,
// then exact sRGB encoding and rounding to 8 bits (docs/theory.md#the-sensor).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "shade/color.h"

namespace shade {

/// Linear RGB radiance per pixel, row-major, row 0 at the top of the picture.
struct Film {
    int width = 0, height = 0;
    std::vector<Rgb> pixels;

    Film() = default;
    Film(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h) {}
    Rgb& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
    const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

/// An 8-bit-per-channel sRGB-encoded RGB image, row 0 at the top.
struct Image8 {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb; ///< 3 bytes per pixel
};

/// Tone-mapping curves, applied per channel to exposed linear radiance.
enum class ToneMap {
    clamp,    ///< min(x, 1)
    reinhard, ///< x / (1 + x)  (Reinhard et al. 2002, "Photographic Tone Reproduction")
    aces,     ///< Narkowicz 2015, "ACES Filmic Tone Mapping Curve" (fitted)
};

/// Sensor settings.
struct SensorSettings {
    float exposure = 0;               ///< EV: radiance is scaled by 2^exposure
    ToneMap tonemap = ToneMap::clamp; ///< curve after exposure
};

/// The tone curve `t` at `x >= 0` (NaN and negatives give 0). Result in [0, 1].
float tonemap(ToneMap t, float x);

/// Film -> 8-bit sRGB image: 2^EV scale, tone curve, exact sRGB encoding, rounding to nearest.
Image8 develop(const Film& film, const SensorSettings& s);

/// Parse "clamp" | "reinhard" | "aces"; false when unknown.
bool parse_tonemap(std::string_view name, ToneMap& out);
/// The names `parse_tonemap` accepts, for messages and help.
inline constexpr std::string_view kToneMapNames[] = {"clamp", "reinhard", "aces"};

} // namespace shade
