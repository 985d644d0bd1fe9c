// The film and the sensor. Renderers write a linear HDR `Film` (radiance per pixel, no
// clamping); the sensor turns it into display values: exposure in EV, a tone-mapping curve,
// then exact sRGB encoding and rounding to 8 bits (docs/theory.md#the-sensor).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "shade/color.h"

namespace shade {

/// Linear RGB radiance per pixel, row-major, row 0 at the top of the picture.
struct Film {
    int width = 0, height = 0;
    std::vector<Rgb> pixels;  ///< premultiplied by coverage (uncovered samples add background)
    std::vector<float> alpha; ///< coverage per pixel in [0, 1]; empty means opaque

    Film() = default;
    Film(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h) {}
    Rgb& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
    const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

/// Plain values per pixel that are not radiance: the value debug views (normals, depth, n.l,
/// ...) and the path tracer's variance. A separate type from `Film`, so the compiler refuses to
/// develop one with the sensor or to write one as radiance; they leave it raw (EXR/PFM/HDR,
/// `encode_value_image`, `write_exr_layers`) or made showable (`aov_display_image`).
struct ValueImage {
    int width = 0, height = 0;
    /// What each channel holds, in order ({"x", "y", "z"} of a normal, {"depth"}, ...): 1 or 3
    /// channels. A file format with three channels stores a one-channel image grey (R = G = B).
    std::vector<std::string> channels;
    /// channels.size() values per pixel, interleaved, row-major, row 0 at the top; each the
    /// mean over the pixel's samples with a sample that hits nothing counting 0 (premultiplied
    /// by coverage, as a film is). Any float: negative, above 1, NaN are kept as they are.
    std::vector<float> values;
    std::vector<float> coverage; ///< per pixel in [0, 1]; empty: every pixel covered

    ValueImage() = default;
    /// A zero image of `channel_names.size()` channels (1 or 3; std::invalid_argument otherwise).
    ValueImage(int w, int h, std::vector<std::string> channel_names)
        : width(w), height(h), channels(std::move(channel_names)) {
        if (channels.size() != 1 && channels.size() != 3)
            throw std::invalid_argument("a value image has 1 or 3 channels");
        values.assign(pixel_count() * channels.size(), 0.0f);
    }
    int channel_count() const { return static_cast<int>(channels.size()); }
    std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
    /// The coverage of a pixel (1 when `coverage` is empty).
    float covered(std::size_t pixel) const { return coverage.empty() ? 1.0f : coverage[pixel]; }
    /// Channel `c` of a pixel over its covered samples (value / coverage); 0 where nothing is covered.
    float mean(std::size_t pixel, int c) const {
        const float a = covered(pixel);
        return a > 0 ? values[pixel * channels.size() + c] / a : 0.0f;
    }
    /// The stored (premultiplied) values of a pixel as three channels: a one-channel image grey.
    Rgb rgb(std::size_t pixel) const {
        const float* v = values.data() + pixel * channels.size();
        return channels.size() == 1 ? Rgb{v[0], v[0], v[0]} : Rgb{v[0], v[1], v[2]};
    }
};

/// Tone-mapping curves (docs/theory.md#the-sensor), applied to exposed linear radiance.
enum class ToneMap {
    clamp,    ///< min(x, 1) per channel
    reinhard, ///< x (1 + x / w^2) / (1 + x) per channel, white point w (Reinhard et al. 2002, eq. 4)
    aces,     ///< Narkowicz 2015, "ACES Filmic Tone Mapping Curve" (fitted), per channel
    agx,      ///< Sobotka's AgX, Wrensch's minimal fit (2023), on the RGB triple
    neutral,  ///< Khronos PBR Neutral (2024), on the RGB triple
};
/// The names of the curves, in enum order.
inline constexpr std::string_view kToneMapNames[] = {"clamp", "reinhard", "aces", "agx", "neutral"};

/// Sensor settings.
struct SensorSettings {
    float exposure = 0;               ///< EV: radiance is scaled by 2^exposure
    ToneMap tonemap = ToneMap::clamp; ///< curve after exposure
    float white = INFINITY;           ///< Reinhard's white point (exposed radiance that maps to 1), > 0
    bool dither = true;               ///< triangular dither of +-1 step when quantising
};

/// The tone curve at exposed radiance `c` (NaN and negatives count as 0). Result in [0, 1]^3,
/// display-linear (before the sRGB encoding).
Rgb tonemap(const SensorSettings& s, Rgb c);

/// A display image: sRGB-encoded values in [0, 1] (3 per pixel, or 4 with straight alpha).
struct DisplayImage {
    int width = 0, height = 0;
    bool has_alpha = false;
    std::vector<float> values;
    int channels() const { return has_alpha ? 4 : 3; }
};

/// Film -> display image: 2^EV scale, tone curve, the sRGB encoding (the fast one, within 2e-6 of
/// srgb_encode). A film with coverage gives straight alpha (colour divided by coverage first),
/// unless `alpha` is false: then the image is opaque, the film's colour as it is (premultiplied:
/// over black).
DisplayImage develop(const Film& film, const SensorSettings& s, bool alpha = true);
/// quantize8(develop(film, s, alpha), s.dither), byte for byte, in one pass and without the
/// image of floats between: what an 8-bit PNG, or a JPEG without alpha, is written from. 3 or 4
/// bytes per pixel (4 where the film has coverage and `alpha` is true). NaN coverage counts as 0.
std::vector<std::uint8_t> develop8(const Film& film, const SensorSettings& s, bool alpha = true);

/// Quantise to 8 bits per channel (round to nearest, with triangular dither when asked; 0 and
/// 1 stay exact). The dither is a hash of pixel and channel: the same image gives the same bytes.
std::vector<std::uint8_t> quantize8(const DisplayImage& img, bool dither);
/// Quantise to 16 bits per channel, as quantize8.
std::vector<std::uint16_t> quantize16(const DisplayImage& img, bool dither);

/// Index of a tone curve by name; false when unknown.
bool parse_tonemap(std::string_view name, ToneMap& out);

} // namespace shade
