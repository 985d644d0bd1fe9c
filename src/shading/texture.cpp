// Texture pyramids and trilinear sampling (see texture.h).
#include "shade/texture.h"

#include "shade/shading.h"

#include <cmath>

namespace shade {

namespace {
int wrap_index(int i, int n, Wrap w) {
    if (i >= 0 && i < n) return i; // inside the texture: every mode (and no division)
    switch (w) {
    case Wrap::clamp:
        return std::clamp(i, 0, n - 1);
    case Wrap::mirror: {
        const int period = 2 * n;
        int m = i % period;
        if (m < 0) m += period;
        return m < n ? m : period - 1 - m;
    }
    case Wrap::repeat:
        break;
    }
    int m = i % n;
    return m < 0 ? m + n : m;
}

// material_alpha, with the colour map's alpha already sampled (1 without a colour map).
float opacity(const Material& m, float color_alpha, Vec2 uv, float lod) {
    float a = m.opacity * color_alpha;
    if (m.opacity_map) a *= m.opacity_map.sample(uv, lod).r;
    return a;
}

Vec4f mix(const Vec4f& a, const Vec4f& b, float t) {
    return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t, a.a + (b.a - a.a) * t};
}

Vec4f bilinear(const Texture::Level& l, Vec2 uv, Wrap wu, Wrap wv) {
    const float x = uv.x * static_cast<float>(l.width) - 0.5f, y = uv.y * static_cast<float>(l.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const std::size_t i0 = wrap_index(x0, l.width, wu), i1 = wrap_index(x0 + 1, l.width, wu);
    const std::size_t r0 = static_cast<std::size_t>(wrap_index(y0, l.height, wv)) * l.width;
    const std::size_t r1 = static_cast<std::size_t>(wrap_index(y0 + 1, l.height, wv)) * l.width;
    const Vec4f* t = l.texels.data();
    const float tx = x - fx, ty = y - fy;
    return mix(mix(t[r0 + i0], t[r0 + i1], tx), mix(t[r1 + i0], t[r1 + i1], tx), ty);
}
} // namespace

std::shared_ptr<Texture> make_texture(int width, int height, std::vector<Vec4f> texels, Wrap wrap_u, Wrap wrap_v) {
    auto t = std::make_shared<Texture>();
    t->wrap_u = wrap_u;
    t->wrap_v = wrap_v;
    t->levels.push_back({width, height, std::move(texels)});
    while (t->levels.back().width > 1 || t->levels.back().height > 1) {
        const Texture::Level& a = t->levels.back();
        Texture::Level b{std::max(1, a.width / 2), std::max(1, a.height / 2), {}};
        b.texels.resize(static_cast<std::size_t>(b.width) * b.height);
        for (int y = 0; y < b.height; ++y)
            for (int x = 0; x < b.width; ++x) {
                Vec4f sum{0, 0, 0, 0};
                int n = 0;
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx) {
                        const int sx = std::min(2 * x + dx, a.width - 1), sy = std::min(2 * y + dy, a.height - 1);
                        const Vec4f& v = a.texels[static_cast<std::size_t>(sy) * a.width + sx];
                        sum = {sum.r + v.r, sum.g + v.g, sum.b + v.b, sum.a + v.a};
                        ++n;
                    }
                b.texels[static_cast<std::size_t>(y) * b.width + x] = {sum.r / n, sum.g / n, sum.b / n, sum.a / n};
            }
        t->levels.push_back(std::move(b));
    }
    return t;
}

Vec4f sample_texture(const Texture& t, Vec2 uv, float lod) {
    if (t.levels.empty()) return {1, 0, 1, 1};
    lod = std::clamp(std::isfinite(lod) ? lod : 0.0f, 0.0f, static_cast<float>(t.levels.size() - 1));
    const int l0 = static_cast<int>(lod);
    const int l1 = std::min(l0 + 1, static_cast<int>(t.levels.size()) - 1);
    const Vec4f a = bilinear(t.levels[l0], uv, t.wrap_u, t.wrap_v);
    if (l1 == l0) return a;
    return mix(a, bilinear(t.levels[l1], uv, t.wrap_u, t.wrap_v), lod - static_cast<float>(l0));
}

float texture_lod(const Material& m, float uv_area) {
    for (const TextureRef* t : {&m.color_map, &m.normal_map, &m.metallic_roughness_map, &m.specular_map,
                                &m.shininess_map, &m.emission_map, &m.opacity_map})
        if (*t) {
            const float s = std::abs(t->scale.x * t->scale.y);
            return mip_level(uv_area * s * static_cast<float>(t->texture->width()) *
                             static_cast<float>(t->texture->height()));
        }
    return 0;
}

Material textured(const Material& m, Vec2 uv, float lod) {
    Material r = m;
    float color_alpha = 1; // the colour map's alpha (for the opacity below)
    if (m.color_map) {
        const Vec4f c = m.color_map.sample(uv, lod);
        color_alpha = c.a;
        const Rgb k{c.r, c.g, c.b};
        if (m.model == ReflectionModel::pbr)
            r.base_color *= k;
        else
            r.diffuse *= k;
        r.ambient *= k;
    }
    if (m.specular_map) {
        const Vec4f c = m.specular_map.sample(uv, lod);
        r.specular *= Rgb{c.r, c.g, c.b};
    }
    if (m.shininess_map) r.shininess *= m.shininess_map.sample(uv, lod).r;
    if (m.emission_map) {
        const Vec4f c = m.emission_map.sample(uv, lod);
        r.emission *= Rgb{c.r, c.g, c.b};
    }
    if (m.metallic_roughness_map) {
        const Vec4f c = m.metallic_roughness_map.sample(uv, lod);
        r.roughness *= c.g;
        r.metallic *= c.b;
    }
    r.opacity = opacity(m, color_alpha, uv, lod); // (the colour map is not sampled a second time)
    r.color_map = r.specular_map = r.shininess_map = r.emission_map = r.metallic_roughness_map = r.opacity_map =
        r.normal_map = {};
    return r;
}

float material_alpha(const Material& m, Vec2 uv, float lod) {
    return opacity(m, m.color_map ? m.color_map.sample(uv, lod).a : 1.0f, uv, lod);
}

TangentFrame triangle_tangent(Vec3 p0, Vec3 p1, Vec3 p2, Vec2 uv0, Vec2 uv1, Vec2 uv2) {
    const Vec3 e1 = p1 - p0, e2 = p2 - p0;
    const float du1 = uv1.x - uv0.x, dv1 = uv1.y - uv0.y, du2 = uv2.x - uv0.x, dv2 = uv2.y - uv0.y;
    const float det = du1 * dv2 - du2 * dv1;
    if (!(std::abs(det) > 1e-20f)) return {{0, 0, 0}, 1};
    const Vec3 dpdu = (e1 * dv2 - e2 * dv1) / det, dpdv = (e2 * du1 - e1 * du2) / det;
    const Vec3 n = cross(e1, e2);
    // The bitangent "up" in the texture is -dP/dv, since v grows downwards here.
    return {normalize(dpdu), dot(cross(n, dpdu), -dpdv) < 0 ? -1.0f : 1.0f};
}

Vec3 perturb_normal(const Material& m, Vec2 uv, float lod, Vec3 n, const TangentFrame& f) {
    if (!m.normal_map || dot(f.tangent, f.tangent) == 0) return n;
    const Vec4f c = m.normal_map.sample(uv, lod);
    const Vec3 local{(c.r * 2 - 1) * m.normal_scale, (c.g * 2 - 1) * m.normal_scale, c.b * 2 - 1};
    const Vec3 t = normalize(f.tangent - n * dot(n, f.tangent)); // Gram-Schmidt against the shading normal
    if (dot(t, t) == 0) return n;
    const Vec3 b = cross(n, t) * f.sign;
    const Vec3 p = normalize(t * local.x + b * local.y + n * local.z);
    return dot(p, p) > 0 ? p : n;
}

std::shared_ptr<Texture> normal_map_from_heights(const Texture& heights, float strength) {
    const Texture::Level& h = heights.levels.at(0);
    const float k = strength * static_cast<float>(std::max(h.width, h.height)) / 32;
    const auto at = [&](int x, int y) {
        x = std::clamp(x, 0, h.width - 1);
        y = std::clamp(y, 0, h.height - 1);
        return h.texels[static_cast<std::size_t>(y) * h.width + x].r;
    };
    std::vector<Vec4f> n(h.texels.size());
    for (int y = 0; y < h.height; ++y)
        for (int x = 0; x < h.width; ++x) {
            // Central differences; texture "up" (+y in tangent space) is towards smaller rows.
            const float dx = (at(x + 1, y) - at(x - 1, y)) * 0.5f, dup = (at(x, y - 1) - at(x, y + 1)) * 0.5f;
            const Vec3 v = normalize(Vec3{-k * dx, -k * dup, 1});
            n[static_cast<std::size_t>(y) * h.width + x] = {v.x * 0.5f + 0.5f, v.y * 0.5f + 0.5f, v.z * 0.5f + 0.5f, 1};
        }
    return make_texture(h.width, h.height, std::move(n), heights.wrap_u, heights.wrap_v);
}

} // namespace shade
