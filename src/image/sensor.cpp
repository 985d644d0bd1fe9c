// The sensor: exposure, tone curves and quantisation to 8-bit sRGB. Films stay linear; this is
// the only place where radiance becomes a display value.
#include <cmath>

#include "shade/image.h"

namespace shade {

float tonemap(ToneMap t, float x) {
    if (!(x > 0)) return 0; // negatives and NaN
    switch (t) {
    case ToneMap::clamp:
        return std::min(x, 1.0f);
    case ToneMap::reinhard:
        return std::isinf(x) ? 1.0f : x / (1 + x);
    case ToneMap::aces: {
        if (std::isinf(x)) return 1.0f;
        // Narkowicz 2015; its input is pre-scaled by 0.6 so that 1.0 maps near mid-tones as
        // in his post, and the output is clamped to [0, 1].
        const float a = 2.51f, b = 0.03f, c = 2.43f, d = 0.59f, e = 0.14f;
        const float y = x * 0.6f;
        return std::clamp(y * (a * y + b) / (y * (c * y + d) + e), 0.0f, 1.0f);
    }
    }
    return 0;
}

Image8 develop(const Film& film, const SensorSettings& s) {
    Image8 img;
    img.width = film.width;
    img.height = film.height;
    img.rgb.resize(film.pixels.size() * 3);
    const float scale = std::exp2(s.exposure);
    for (std::size_t i = 0; i < film.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const float v = srgb_encode(tonemap(s.tonemap, film.pixels[i][c] * scale));
            img.rgb[3 * i + c] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
        }
    return img;
}

bool parse_tonemap(std::string_view name, ToneMap& out) {
    for (int i = 0; i < 3; ++i)
        if (name == kToneMapNames[i]) {
            out = static_cast<ToneMap>(i);
            return true;
        }
    return false;
}

} // namespace shade
