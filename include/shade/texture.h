// Textures: RGBA images with a mip pyramid, sampled bilinearly within and linearly between mip
// levels (trilinear), with repeat, clamp or mirrored wrapping per axis (docs/theory.md#textures).
// Texels are linear: colour images are sRGB-decoded when loaded, data images (normal maps,
// metallic-roughness) are not.
#pragma once

#include <memory>
#include <vector>

#include "shade/math.h"

namespace shade {

/// A 4-component value (linear RGB and alpha).
struct Vec4f {
    float r = 0, g = 0, b = 0, a = 1;
};

/// How texture coordinates outside [0, 1) map into the image (glTF/OpenGL wrap modes).
enum class Wrap { repeat, clamp, mirror };

/// An RGBA image and its mip pyramid; level 0 is the image, each next level half the size
/// (box filtered), down to 1 x 1. Row 0 is the top of the image: uv (0, 0) is its top-left corner.
struct Texture {
    struct Level {
        int width = 0, height = 0;
        std::vector<Vec4f> texels;
    };
    std::vector<Level> levels;
    Wrap wrap_u = Wrap::repeat, wrap_v = Wrap::repeat;

    int width() const { return levels.empty() ? 0 : levels[0].width; }
    int height() const { return levels.empty() ? 0 : levels[0].height; }
};

/// A texture with its mip pyramid from `texels` (width x height, row 0 on top).
std::shared_ptr<Texture> make_texture(int width, int height, std::vector<Vec4f> texels, Wrap wrap_u = Wrap::repeat,
                                      Wrap wrap_v = Wrap::repeat);

/// The texture at `uv`, bilinear within levels and linear between them; `lod` is the mip level
/// (0 = full resolution; clamped to the pyramid).
Vec4f sample_texture(const Texture& t, Vec2 uv, float lod);

/// A tangent-space normal map from a height map (its red channel, 0..1): central differences,
/// the height range 1 standing for 1/32 of the map's larger side times `strength` (MTL -bm).
std::shared_ptr<Texture> normal_map_from_heights(const Texture& heights, float strength);

/// The mip level for a footprint: `texels_per_sample` is the texture area (in texels of level 0)
/// that one sample covers; lod = 0.5 log2 of it (Williams 1983, "Pyramidal parametrics").
inline float mip_level(float texels_per_sample) {
    return texels_per_sample > 1 ? 0.5f * std::log2(texels_per_sample) : 0.0f;
}

struct Material;
/// The mip level for a material's textures when one sample covers `uv_area` of texture space
/// (its first texture's size decides).
float texture_lod(const Material& m, float uv_area);

/// A texture as a material uses it: the image and KHR_texture_transform's offset, rotation
/// (radians, counter-clockwise) and scale, applied as uv' = T R S uv.
struct TextureRef {
    std::shared_ptr<const Texture> texture;
    Vec2 offset{0, 0}, scale{1, 1};
    float rotation = 0;

    explicit operator bool() const { return texture != nullptr; }
    Vec2 transform(Vec2 uv) const {
        // Unrotated (nearly every map): without the cosine and sine of 0; the same values up to
        // the sign of a zero (and NaN for infinite coordinates, which sample nothing either way).
        if (rotation == 0) return {uv.x * scale.x + offset.x, uv.y * scale.y + offset.y};
        const float c = std::cos(rotation), s = std::sin(rotation);
        const Vec2 su{uv.x * scale.x, uv.y * scale.y};
        return {c * su.x + s * su.y + offset.x, -s * su.x + c * su.y + offset.y};
    }
    Vec4f sample(Vec2 uv, float lod) const { return sample_texture(*texture, transform(uv), lod); }
};

} // namespace shade
