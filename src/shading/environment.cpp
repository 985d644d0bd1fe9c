// Environment light: uniform colour or an equirectangular image, and the measured-metal table
// lookup. Pure functions of the data, shared by the rasterizer (environment-map reflection,
// background) and the ray tracer (escaping rays); and the environment as a light for the
// rasterizer: irradiance and glossy maps integrated once per image (theory.md#environment-lighting).
#include <algorithm>
#include <array>
#include <cctype>

#include <tbb/parallel_for.h>

#include "metals_data.h"
#include "shade/sampling.h"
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

// Bilinear lookup at equirectangular coordinates uv (u wraps, v clamps).
Rgb bilinear(const EnvironmentImage& img, Vec2 uv) {
    const float x = uv.x * static_cast<float>(img.width) - 0.5f, y = uv.y * static_cast<float>(img.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const float tx = x - fx, ty = y - fy;
    const Rgb top = lerp(texel(img, x0, y0), texel(img, x0 + 1, y0), tx);
    const Rgb bottom = lerp(texel(img, x0, y0 + 1), texel(img, x0 + 1, y0 + 1), tx);
    return lerp(top, bottom, ty);
}
// The prefiltered maps' lookup: texel centres in u (wrapping), rows from pole to pole in v (row 0
// at the zenith, the last at the nadir), so that a lookup near a pole interpolates towards the
// pole's own value instead of holding the nearest row's.
Rgb pole_to_pole(const EnvironmentImage& map, Vec2 uv) {
    const float x = uv.x * static_cast<float>(map.width) - 0.5f;
    const float y = std::clamp(uv.y, 0.0f, 1.0f) * static_cast<float>(map.height - 1);
    const float fx = std::floor(x), fy = std::min(std::floor(y), static_cast<float>(std::max(map.height - 2, 0)));
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const float tx = x - fx, ty = y - fy;
    const Rgb top = lerp(texel(map, x0, y0), texel(map, x0 + 1, y0), tx);
    const Rgb bottom = lerp(texel(map, x0, y0 + 1), texel(map, x0 + 1, y0 + 1), tx);
    return lerp(top, bottom, ty);
}
} // namespace

Vec2 environment_uv(Vec3 r) {
    return {0.5f + std::atan2(r.x, -r.z) / (2 * kPi), std::acos(std::clamp(r.y, -1.0f, 1.0f)) / kPi};
}

Vec3 environment_direction(Vec2 uv) {
    const float theta = uv.y * kPi, phi = (uv.x - 0.5f) * 2 * kPi;
    return {std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
}

Vec3 environment_to_image(const Environment& env, Vec3 d) {
    const float c = env.rotation.cos(), s = env.rotation.sin();
    return {c * d.x - s * d.z, d.y, s * d.x + c * d.z};
}

Vec3 environment_from_image(const Environment& env, Vec3 r) {
    const float c = env.rotation.cos(), s = env.rotation.sin();
    return {c * r.x + s * r.z, r.y, -s * r.x + c * r.z};
}

Rgb environment_radiance(const Environment& env, Vec3 d) {
    if (!env.image) return env.color * env.intensity;
    return bilinear(*env.image, environment_uv(environment_to_image(env, d))) * env.intensity;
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

// ---- the environment as a light (theory.md#environment-lighting) -----------------------------

namespace detail {

/// The exponents of the glossy maps: each prefilters with the normalised Phong lobe
/// (e + 1) / (2 pi) cos^e; a lookup interpolates between neighbours in log e.
inline constexpr std::array<float, 8> kGlossyExponents{0, 1, 4, 16, 64, 256, 1024, 4096};
// Map width and source width (of the box-filtered image integrated) per exponent: the map's texels
// stay below the lobe's width, the source's texels below half of it.
inline constexpr std::array<int, 8> kGlossyWidth{64, 64, 64, 64, 128, 128, 256, 256};
inline constexpr std::array<int, 8> kGlossySource{128, 128, 128, 128, 256, 256, 512, 1024};
// The suns are found at kSunSource; the rest is integrated at kIrradianceSource.
inline constexpr int kIrradianceWidth = 128, kIrradianceSource = 128, kSunSource = 256;
// The brightest texels of the irradiance source (at most this many, each brighter than
// kSunContrast x the mean radiance) are kept as directions: their max(n.w, 0) is evaluated
// exactly per point, so the map interpolates only the smooth rest (no kink at a sun's terminator).
inline constexpr int kSunTexels = 64;
inline constexpr float kSunContrast = 4;
// Lobe weights below this fraction of the peak are left out of the glossy integrals.
inline constexpr float kLobeCut = 1e-3f;

struct PrefilteredMaps {
    EnvironmentImage irradiance;            // E(n) / pi without the suns, image frame
    std::vector<Vec3> sun_directions;       // image frame
    std::vector<Rgb> sun_power;             // L dOmega / pi of each sun texel
    std::array<EnvironmentImage, 8> glossy; // per kGlossyExponents, image frame
};

} // namespace detail

namespace {

// The image box-filtered to `width` (at most its own) with solid-angle weights, and the solid angle
// of each of its rows.
struct Source {
    EnvironmentImage img;
    std::vector<float> row_solid_angle, cos_theta, sin_theta, cos_phi, sin_phi;
};

Source make_source(const EnvironmentImage& in, int width) {
    Source s;
    const int w = std::min(width, in.width);
    const int h = std::max(1, static_cast<int>(static_cast<long long>(in.height) * w / in.width));
    s.img.width = w;
    s.img.height = h;
    if (w == in.width && h == in.height) {
        s.img.texels = in.texels;
    } else {
        std::vector<Rgb> sum(static_cast<std::size_t>(w) * h, Rgb{0, 0, 0});
        std::vector<double> weight(sum.size(), 0);
        for (int y = 0; y < in.height; ++y) {
            const double t0 = kPi * y / in.height, t1 = kPi * (y + 1) / in.height;
            const double sa = std::cos(t0) - std::cos(t1);
            const int yy = static_cast<int>(static_cast<long long>(y) * h / in.height);
            for (int x = 0; x < in.width; ++x) {
                const std::size_t k =
                    static_cast<std::size_t>(yy) * w + static_cast<int>(static_cast<long long>(x) * w / in.width);
                sum[k] += in.texels[static_cast<std::size_t>(y) * in.width + x] * static_cast<float>(sa);
                weight[k] += sa;
            }
        }
        s.img.texels.resize(sum.size());
        for (std::size_t k = 0; k < sum.size(); ++k)
            s.img.texels[k] = weight[k] > 0 ? sum[k] / static_cast<float>(weight[k]) : Rgb{0, 0, 0};
    }
    for (int y = 0; y < h; ++y) {
        const double t0 = kPi * y / h, t1 = kPi * (y + 1) / h, tc = kPi * (y + 0.5) / h;
        s.row_solid_angle.push_back(static_cast<float>((std::cos(t0) - std::cos(t1)) * 2 * kPi / w));
        s.cos_theta.push_back(static_cast<float>(std::cos(tc)));
        s.sin_theta.push_back(static_cast<float>(std::sin(tc)));
    }
    for (int x = 0; x < w; ++x) {
        const double phi = (static_cast<double>(x) + 0.5) / w * 2 * kPi - kPi;
        s.cos_phi.push_back(static_cast<float>(std::cos(phi)));
        s.sin_phi.push_back(static_cast<float>(std::sin(phi)));
    }
    return s;
}

// sum_i w(cos_i) L_i dOmega_i / sum_i w(cos_i) dOmega_i over the source texels i whose centre lies
// within acos(cos_max) of unit r (cos_i = r.w_i > cos_max), visiting only the rows and columns that
// can hold such texels.
template <class Weight> Rgb lobe_mean(const Source& s, Vec3 r, float cos_max, const Weight& weight) {
    const int w = s.img.width, h = s.img.height;
    const double theta_r = std::acos(std::clamp(static_cast<double>(r.y), -1.0, 1.0));
    const double theta_max = std::acos(std::clamp(static_cast<double>(cos_max), -1.0, 1.0));
    const double row = kPi / h, col = 2 * kPi / w;
    const int y0 = std::max(0, static_cast<int>(std::floor((theta_r - theta_max) / row)) - 1);
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil((theta_r + theta_max) / row)) + 1);
    const double sin_r = std::sin(theta_r);
    const double phi_r = std::atan2(r.x, -r.z);
    Rgb sum{0, 0, 0};
    double wsum = 0;
    for (int y = y0; y <= y1; ++y) {
        const double ct = s.cos_theta[y], st = s.sin_theta[y];
        // cos(angle) = cos_t cos_r + sin_t sin_r cos(dphi) > cos_max  <=>  cos(dphi) > c.
        int xa = 0, xb = w - 1;
        const double denom = st * sin_r;
        if (denom > 1e-9) {
            const double c = (cos_max - ct * r.y) / denom;
            if (c > 1 + 1e-6 && theta_max < kPi) continue;
            if (c > -1) {
                const double dphi = std::acos(std::min(c, 1.0)) + col;
                if (dphi < kPi) {
                    xa = static_cast<int>(std::floor((phi_r - dphi + kPi) / col));
                    xb = static_cast<int>(std::ceil((phi_r + dphi + kPi) / col));
                }
            }
        }
        if (xb - xa + 1 > w) xa = 0, xb = w - 1;
        Rgb row_sum{0, 0, 0};
        double row_w = 0;
        for (int xi = xa; xi <= xb; ++xi) {
            const int x = ((xi % w) + w) % w;
            const float cos_i =
                static_cast<float>(ct) * r.y + static_cast<float>(st) * (r.x * s.sin_phi[x] - r.z * s.cos_phi[x]);
            if (cos_i <= cos_max) continue;
            const float wi = weight(cos_i);
            row_sum += s.img.texels[static_cast<std::size_t>(y) * w + x] * wi;
            row_w += wi;
        }
        sum += row_sum * s.row_solid_angle[y];
        wsum += row_w * s.row_solid_angle[y];
    }
    return wsum > 0 ? sum / static_cast<float>(wsum) : Rgb{0, 0, 0};
}

// A width x (width/2 + 1) map (pole to pole, read with pole_to_pole) whose texel at direction r
// holds lobe_mean(source, r, ...).
template <class Weight> EnvironmentImage lobe_map(const Source& s, int width, float cos_max, const Weight& weight) {
    EnvironmentImage out;
    out.width = width;
    out.height = width / 2 + 1;
    out.texels.resize(static_cast<std::size_t>(out.width) * out.height);
    tbb::parallel_for(0, out.height, [&](int y) {
        for (int x = 0; x < out.width; ++x) {
            const Vec2 uv{(static_cast<float>(x) + 0.5f) / static_cast<float>(out.width),
                          static_cast<float>(y) / static_cast<float>(out.height - 1)};
            out.texels[static_cast<std::size_t>(y) * out.width + x] =
                lobe_mean(s, environment_direction(uv), cos_max, weight);
        }
    });
    return out;
}

// c^e for c in [cos_max, 1], tabulated and interpolated linearly (std::pow per texel was most of
// the prefiltering's time); the table's relative error is below 1e-5 for every stored exponent.
class PowerTable {
  public:
    PowerTable(float e, float cos_max) : m_lo(cos_max), m_scale(kN / std::max(1 - cos_max, 1e-12f)) {
        for (int i = 0; i <= kN; ++i)
            m_t[static_cast<std::size_t>(i)] =
                e > 0 ? static_cast<float>(std::pow(static_cast<double>(cos_max) + (1.0 - cos_max) * i / kN, e)) : 1.0f;
    }
    float operator()(float c) const {
        const float x = std::clamp((c - m_lo) * m_scale, 0.0f, static_cast<float>(kN));
        const int i = std::min(static_cast<int>(x), kN - 1);
        return std::lerp(m_t[static_cast<std::size_t>(i)], m_t[static_cast<std::size_t>(i) + 1], x - i);
    }

  private:
    static constexpr int kN = 4096;
    float m_lo, m_scale;
    std::array<float, kN + 1> m_t{};
};

std::shared_ptr<const detail::PrefilteredMaps> prefilter(const EnvironmentImage& img) {
    auto maps = std::make_shared<detail::PrefilteredMaps>();
    if (img.width <= 0 || img.height <= 0 || img.texels.empty()) return maps;
    // E(n) / pi = sum L max(n.w, 0) dOmega / sum max(n.w, 0) dOmega (the denominator is pi up to the
    // quadrature's error, so a uniform image gives its radiance exactly).
    Source src = make_source(img, detail::kSunSource);
    {
        // The suns: the brightest texels by luminance x solid angle, moved out of the map.
        std::vector<std::pair<float, std::size_t>> power;
        double mean = 0;
        for (int y = 0; y < src.img.height; ++y)
            for (int x = 0; x < src.img.width; ++x) {
                const std::size_t k = static_cast<std::size_t>(y) * src.img.width + x;
                const float l = luminance(src.img.texels[k]);
                mean += static_cast<double>(l) * src.row_solid_angle[y];
                power.push_back({l * src.row_solid_angle[y], k});
            }
        mean /= 4 * kPi;
        const std::size_t count = std::min<std::size_t>(detail::kSunTexels, power.size());
        std::partial_sort(power.begin(), power.begin() + static_cast<std::ptrdiff_t>(count), power.end(),
                          [](const auto& a, const auto& b) { return a.first > b.first; });
        for (std::size_t i = 0; i < count; ++i) {
            const std::size_t k = power[i].second;
            const int y = static_cast<int>(k / src.img.width), x = static_cast<int>(k % src.img.width);
            if (luminance(src.img.texels[k]) <= detail::kSunContrast * mean) break;
            maps->sun_directions.push_back(environment_direction(
                {(x + 0.5f) / static_cast<float>(src.img.width), (y + 0.5f) / static_cast<float>(src.img.height)}));
            maps->sun_power.push_back(src.img.texels[k] * (src.row_solid_angle[y] / kPi));
            src.img.texels[k] = {0, 0, 0};
        }
    }
    maps->irradiance =
        lobe_map(make_source(src.img, detail::kIrradianceSource),
                 std::min(detail::kIrradianceWidth, std::max(32, img.width)), 0.0f, [](float c) { return c; });
    for (std::size_t k = 0; k < detail::kGlossyExponents.size(); ++k) {
        const float e = detail::kGlossyExponents[k];
        const float cos_max = e > 0 ? std::pow(detail::kLobeCut, 1 / e) : 0.0f;
        const int width = std::min(detail::kGlossyWidth[k], std::max(32, img.width));
        maps->glossy[k] = lobe_map(make_source(img, detail::kGlossySource[k]), width, cos_max, PowerTable(e, cos_max));
    }
    return maps;
}

// The split-sum tables of the pbr model (Karis 2013, "Real Shading in Unreal Engine 4"), integrated
// numerically: for n.v and roughness, A and B with int F D V cos dw = F0 A + B under a white
// environment, F = F0 + (1 - F0)(1 - v.h)^5; and C(n.v) = the cosine-weighted mean of (1 - v.h)^5,
// for the diffuse lobe's (1 - F) factor.
struct PbrTables {
    static constexpr int kN = 32;
    std::array<float, kN * kN> a{}, b{};
    std::array<float, kN> c{};
    PbrTables() {
        constexpr int kSamples = 512;
        for (int i = 0; i < kN; ++i) {
            const float n_dot_v = std::max(static_cast<float>(i) / (kN - 1), 1e-4f);
            const Vec3 v{std::sqrt(1 - n_dot_v * n_dot_v), 0, n_dot_v};
            double cm = 0;
            for (int s = 0; s < kSamples; ++s) {
                // Cosine-weighted l (Malley), for C.
                const float u1 = (static_cast<float>(s) + 0.5f) / kSamples, u2 = radical_inverse(s);
                const float r = std::sqrt(u1), phi = 2 * kPi * u2;
                const Vec3 l{r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1 - u1))};
                const Vec3 hh = normalize(l + v);
                const float m = std::clamp(1 - dot(v, hh), 0.0f, 1.0f);
                cm += m * m * m * m * m;
            }
            c[i] = static_cast<float>(cm / kSamples);
            for (int j = 0; j < kN; ++j) {
                const float rough = static_cast<float>(j) / (kN - 1);
                const float alpha = std::max(rough * rough, 1e-3f), a2 = alpha * alpha;
                double sa = 0, sb = 0;
                for (int s = 0; s < kSamples; ++s) {
                    // h with density D(h) cos(theta_h) (Walter et al. 2007, eq. 35).
                    const float u1 = (static_cast<float>(s) + 0.5f) / kSamples, u2 = radical_inverse(s);
                    const float cos2 = (1 - u1) / (1 + (a2 - 1) * u1);
                    const float ch = std::sqrt(cos2), sh = std::sqrt(std::max(0.0f, 1 - cos2)), phi = 2 * kPi * u2;
                    const Vec3 h{sh * std::cos(phi), sh * std::sin(phi), ch};
                    const float v_dot_h = dot(v, h);
                    const Vec3 l = 2 * v_dot_h * h - v;
                    if (l.z <= 0 || v_dot_h <= 0) continue;
                    // f cos / pdf(l) = D V cos_l / (D cos_h / (4 v.h)).
                    const float wgt = smith_ggx_visibility(l.z, n_dot_v, alpha) * l.z * 4 * v_dot_h / ch;
                    const float m = 1 - v_dot_h, m5 = m * m * m * m * m;
                    sa += (1 - m5) * wgt;
                    sb += m5 * wgt;
                }
                a[i * kN + j] = static_cast<float>(sa / kSamples);
                b[i * kN + j] = static_cast<float>(sb / kSamples);
            }
        }
    }
    // Bilinear in (n.v, roughness).
    static float lookup(const std::array<float, kN * kN>& t, float n_dot_v, float rough) {
        const float x = std::clamp(n_dot_v, 0.0f, 1.0f) * (kN - 1), y = std::clamp(rough, 0.0f, 1.0f) * (kN - 1);
        const int x0 = std::min(static_cast<int>(x), kN - 2), y0 = std::min(static_cast<int>(y), kN - 2);
        const float tx = x - x0, ty = y - y0;
        const float top = std::lerp(t[x0 * kN + y0], t[(x0 + 1) * kN + y0], tx);
        const float bot = std::lerp(t[x0 * kN + y0 + 1], t[(x0 + 1) * kN + y0 + 1], tx);
        return std::lerp(top, bot, ty);
    }
    float lookup_c(float n_dot_v) const {
        const float x = std::clamp(n_dot_v, 0.0f, 1.0f) * (kN - 1);
        const int x0 = std::min(static_cast<int>(x), kN - 2);
        return std::lerp(c[x0], c[x0 + 1], x - x0);
    }
};

const PbrTables& pbr_tables() {
    static const PbrTables tables;
    return tables;
}

} // namespace

std::shared_ptr<const detail::PrefilteredMaps> detail::PrefilterCache::get(const EnvironmentImage& image) const {
    std::lock_guard lock(m_mutex);
    if (!m_maps) m_maps = prefilter(image);
    return m_maps;
}

EnvironmentLighting::EnvironmentLighting(const Environment& env) : m_env(&env) {
    if (env.image) m_maps = env.image->prefiltered.get(*env.image);
}

Rgb EnvironmentLighting::irradiance(Vec3 n) const {
    if (!m_maps) return m_env->color * m_env->intensity;
    if (m_maps->irradiance.texels.empty()) return {0, 0, 0};
    const Vec3 r = environment_to_image(*m_env, n);
    Rgb e = pole_to_pole(m_maps->irradiance, environment_uv(r));
    for (std::size_t k = 0; k < m_maps->sun_directions.size(); ++k)
        e += m_maps->sun_power[k] * std::max(dot(r, m_maps->sun_directions[k]), 0.0f);
    return e * m_env->intensity;
}

Rgb EnvironmentLighting::radiance(Vec3 r, float e) const {
    if (!m_maps) return m_env->color * m_env->intensity;
    if (m_maps->irradiance.texels.empty()) return {0, 0, 0};
    const auto& ex = detail::kGlossyExponents;
    const Vec2 uv = environment_uv(environment_to_image(*m_env, r));
    const auto level = [&](std::size_t k) { return pole_to_pole(m_maps->glossy[k], uv); };
    e = std::max(e, 0.0f);
    Rgb l;
    if (e <= ex[1]) {
        l = lerp(level(0), level(1), e);
    } else if (e >= ex.back()) {
        // Past the narrowest map, towards the image itself (the mirror limit) over two octaves.
        const float t = std::min(std::log2(e / ex.back()) / 2, 1.0f);
        l = lerp(level(ex.size() - 1), bilinear(*m_env->image, uv), t);
    } else {
        std::size_t k = 1;
        while (ex[k + 1] < e) ++k;
        l = lerp(level(k), level(k + 1), std::log(e / ex[k]) / std::log(ex[k + 1] / ex[k]));
    }
    return l * m_env->intensity;
}

void add_environment_light(ShadingTerms& t, const Material& m, const EnvironmentLighting& env, Vec3 n, Vec3 v) {
    const float n_dot_v = std::max(dot(n, v), 0.0f);
    const Vec3 r = normalize(reflect(v, n));
    if (m.model == ReflectionModel::pbr) {
        // Split sum: int F D V cos L dw ~ L_prefiltered(r) (F0 A + B); the GGX lobe's Blinn exponent is
        // 2 / alpha^2 - 2 (ggx_blinn_exponent, as convert_model), a quarter of it about r (as for Blinn-Phong below).
        // Diffuse: (1 - metallic) base E / pi times the cosine-weighted mean of the (1 - F) factor, (1 - F0) (1 - C).
        const PbrTables& tab = pbr_tables();
        const float f0d = pbr_dielectric_f0(m);
        t.diffuse += m.base_color * env.irradiance(n) * ((1 - m.metallic) * (1 - f0d) * (1 - tab.lookup_c(n_dot_v)));
        const float a = PbrTables::lookup(tab.a, n_dot_v, m.roughness),
                    b = PbrTables::lookup(tab.b, n_dot_v, m.roughness);
        t.specular +=
            (pbr_f0(m) * a + Rgb{b, b, b}) * env.radiance(r, std::max(ggx_blinn_exponent(pbr_alpha(m)), 0.0f) / 4);
        return;
    }
    t.diffuse += m.diffuse * env.irradiance(n);
    if (m.model == ReflectionModel::lambert || max_component(m.specular) <= 0) return;
    // The lobe about r: Phong's exactly; Blinn-Phong's (n.h)^alpha as Phong's (r.w)^(alpha / 4).
    const bool blinn = m.model == ReflectionModel::blinn_phong;
    const float e = blinn ? m.shininess / 4 : m.shininess;
    // The lobe's integral under a white environment (the lecture's units: f_s = ks lobe / (pi cos)):
    // (1 / pi) int (r.w)^e dw = 2 / (e + 1); normalised lobes reflect ks at normal incidence, ~ n.r
    // elsewhere.
    const float weight = m.normalized ? std::max(dot(n, r), 0.0f) : 2 / (e + 1);
    Rgb spec = m.specular * env.radiance(r, e) * weight;
    if (m.fresnel_specular) spec *= fresnel_reflectance(m, n_dot_v, true);
    t.specular += spec;
}

} // namespace shade
