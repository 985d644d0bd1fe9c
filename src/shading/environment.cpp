// Environment light: uniform colour or an equirectangular image, and the measured-metal table
// lookup. Pure functions of the data, shared by the rasterizer (environment-map reflection,
// background) and the ray tracer (escaping rays).
#include <cctype>

#include "metals_data.h"
#include "shade/shading.h"

namespace shade {

std::span<const MeasuredMetal> measured_metals() { return detail::kMeasuredMetals; }

const MeasuredMetal* find_metal(std::string_view name) {
    auto same = [](std::string_view a, std::string_view b) {
        if (a.size() != b.size()) return false;
        for (std::size_t i = 0; i < a.size(); ++i)
            if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
                return false;
        return true;
    };
    for (const MeasuredMetal& m : detail::kMeasuredMetals)
        if (same(name, m.name) || same(name, m.symbol)) return &m;
    if (same(name, "aluminum")) return find_metal("aluminium");
    return nullptr;
}

namespace {
Rgb texel(const EnvironmentImage& img, int x, int y) {
    x %= img.width;
    if (x < 0) x += img.width;
    y = std::clamp(y, 0, img.height - 1);
    return img.texels[static_cast<std::size_t>(y) * img.width + x];
}
} // namespace

Rgb environment_radiance(const Environment& env, Vec3 d) {
    if (!env.image) return env.color * env.intensity;
    const EnvironmentImage& img = *env.image;
    // Undo the environment's rotation about +y.
    const float c = std::cos(env.rotation), s = std::sin(env.rotation);
    const Vec3 r{c * d.x - s * d.z, d.y, s * d.x + c * d.z};
    const float u = 0.5f + std::atan2(r.x, -r.z) / (2 * kPi);
    const float v = std::acos(std::clamp(r.y, -1.0f, 1.0f)) / kPi;
    const float x = u * static_cast<float>(img.width) - 0.5f, y = v * static_cast<float>(img.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const float tx = x - fx, ty = y - fy;
    const Rgb top = lerp(texel(img, x0, y0), texel(img, x0 + 1, y0), tx);
    const Rgb bottom = lerp(texel(img, x0, y0 + 1), texel(img, x0 + 1, y0 + 1), tx);
    return lerp(top, bottom, ty) * env.intensity;
}

Rgb environment_mean(const Environment& env) {
    if (!env.image) return env.color * env.intensity;
    const EnvironmentImage& img = *env.image;
    // Each row covers the solid angle 2pi/width * (cos(theta0) - cos(theta1)) per texel.
    Rgb sum{0, 0, 0};
    double weight = 0;
    for (int y = 0; y < img.height; ++y) {
        const float t0 = kPi * static_cast<float>(y) / img.height, t1 = kPi * static_cast<float>(y + 1) / img.height;
        const float w = std::cos(t0) - std::cos(t1);
        Rgb row{0, 0, 0};
        for (int x = 0; x < img.width; ++x) row += img.texels[static_cast<std::size_t>(y) * img.width + x];
        sum += row * w;
        weight += static_cast<double>(w) * img.width;
    }
    return sum * static_cast<float>(1.0 / weight) * env.intensity;
}

Rgb environment_reflection(const Material& m, const Environment& env, Vec3 n, Vec3 v) {
    if (max_component(m.reflection) <= 0 || !has_environment(env)) return {0, 0, 0};
    const Rgb f = fresnel_reflectance(m, std::max(dot(n, v), 0.0f), true);
    return m.reflection * f * environment_radiance(env, normalize(reflect(v, n)));
}

} // namespace shade
