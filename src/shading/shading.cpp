// Light evaluation and the two lighting equations (the lecture's and OpenGL 2.1's). The
// per-light dispatch over the Light variant happens here and nowhere else.
#include "shade/shading.h"

#include "shading/lighting_kernel.h"

#include <complex>

namespace shade {

namespace {
template <class... F> struct Overload : F... { using F::operator()...; };
template <class... F> Overload(F...) -> Overload<F...>;

} // namespace

FresnelAmplitudes fresnel_dielectric_amplitudes(float cos_i, float eta) {
    cos_i = std::clamp(cos_i, 0.0f, 1.0f);
    const float sin2_t = (1 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1) return {1, 1}; // total internal reflection
    const float cos_t = std::sqrt(1 - sin2_t);
    return {(eta * cos_i - cos_t) / (eta * cos_i + cos_t), (cos_i - eta * cos_t) / (cos_i + eta * cos_t)};
}

float fresnel_dielectric(float cos_i, float eta) {
    if (cos_i < 0) {
        cos_i = -cos_i;
        eta = 1 / eta;
    }
    const FresnelAmplitudes r = fresnel_dielectric_amplitudes(cos_i, eta);
    return 0.5f * (r.parallel * r.parallel + r.perpendicular * r.perpendicular);
}

float fresnel_conductor(float cos_i, float eta, float k) {
    using C = std::complex<float>;
    cos_i = std::clamp(cos_i, 0.0f, 1.0f);
    const C n(eta, k);
    const C sin2_t = (1 - cos_i * cos_i) / (n * n);
    const C cos_t = std::sqrt(C(1) - sin2_t);
    const C r_par = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    const C r_perp = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    return 0.5f * (std::norm(r_par) + std::norm(r_perp));
}

float fresnel_conductor_approx(float cos_i, float eta, float k) {
    cos_i = std::clamp(cos_i, 0.0f, 1.0f);
    const float c2 = cos_i * cos_i, nk = eta * eta + k * k, two_n_c = 2 * eta * cos_i;
    const float r_par2 = (nk * c2 - two_n_c + 1) / (nk * c2 + two_n_c + 1);
    const float r_perp2 = (nk - two_n_c + c2) / (nk + two_n_c + c2);
    return 0.5f * (r_par2 + r_perp2);
}

Rgb fresnel_reflectance(const Material& m, float cos_i, bool entering) {
    const float eta = entering ? m.ior : 1 / m.ior;
    switch (m.fresnel) {
    case FresnelMode::none:
        return {1, 1, 1};
    case FresnelMode::schlick: {
        // Inside a denser medium, Schlick's formula takes the transmitted angle (and TIR gives 1).
        float c = cos_i;
        if (eta < 1) {
            const float sin2_t = (1 - cos_i * cos_i) / (eta * eta);
            if (sin2_t >= 1) return {1, 1, 1};
            c = std::sqrt(1 - sin2_t);
        }
        const Rgb f0 = m.f0 ? *m.f0 : Rgb{1, 1, 1} * schlick_f0(m.ior);
        return {fresnel_schlick(c, f0.x), fresnel_schlick(c, f0.y), fresnel_schlick(c, f0.z)};
    }
    case FresnelMode::dielectric: {
        const float f = fresnel_dielectric(cos_i, eta);
        return {f, f, f};
    }
    case FresnelMode::conductor:
        return {fresnel_conductor(cos_i, m.eta.x, m.k.x), fresnel_conductor(cos_i, m.eta.y, m.k.y),
                fresnel_conductor(cos_i, m.eta.z, m.k.z)};
    case FresnelMode::conductor_approx:
        return {fresnel_conductor_approx(cos_i, m.eta.x, m.k.x), fresnel_conductor_approx(cos_i, m.eta.y, m.k.y),
                fresnel_conductor_approx(cos_i, m.eta.z, m.k.z)};
    }
    return {1, 1, 1};
}

namespace kernel {
LightParams light_params(const Light& light) {
    LightParams lp;
    lp.color = light_color(light);
    std::visit(Overload{
                   [&](const DirectionalLight& d) { lp.direction = d.direction; },
                   [&](const PointLight& pt) {
                       lp.type = LightParams::point;
                       lp.position = pt.position;
                       lp.attenuation = pt.attenuation;
                   },
                   [&](const SpotLight& s) {
                       lp.type = LightParams::spot;
                       lp.position = s.position;
                       lp.direction = s.direction;
                       lp.attenuation = s.attenuation;
                       lp.cos_outer = std::cos(s.cutoff);
                       lp.exponent = s.exponent;
                       lp.fade = s.inner_cutoff.has_value();
                       if (s.inner_cutoff) lp.cos_inner = std::cos(*s.inner_cutoff);
                   },
               },
               light);
    return lp;
}
} // namespace kernel

float distance_attenuation(const Attenuation& a, float d) { return kernel::distance_attenuation(a, d); }
float spot_factor(float cos_theta_s, float cos_cutoff, float exponent) {
    return cos_theta_s >= cos_cutoff ? kernel::spot_power(cos_theta_s, exponent, MathMode::exact) : 0.0f;
}
float spot_cone_fade(float cos_theta_s, float cos_inner, float cos_outer) {
    return kernel::spot_cone_fade(cos_theta_s, cos_inner, cos_outer);
}
float phong_lobe(Vec3 n, Vec3 l, Vec3 v, float alpha) {
    return kernel::phong_lobe<float>({n.x, n.y, n.z}, {l.x, l.y, l.z}, {v.x, v.y, v.z}, dot(n, l), alpha,
                                     MathMode::exact);
}
float blinn_phong_lobe(Vec3 n, Vec3 l, Vec3 v, float alpha) {
    return kernel::blinn_phong_lobe<float>({n.x, n.y, n.z}, {l.x, l.y, l.z}, {v.x, v.y, v.z}, alpha, MathMode::exact);
}

namespace {
LightIncidence incidence_of(const kernel::LightParams& lp, Vec3 p, MathMode math) {
    const kernel::Incidence<float> k = kernel::incidence<float>(lp, {p.x, p.y, p.z}, math);
    LightIncidence inc;
    inc.l = {k.l.x, k.l.y, k.l.z};
    inc.distance = k.distance;
    inc.attenuation = k.attenuation;
    inc.spot = k.spot;
    return inc;
}
} // namespace

LightIncidence light_incidence(const Light& light, Vec3 p, Vec3 light_point, MathMode math) {
    kernel::LightParams lp = kernel::light_params(light);
    if (lp.type != kernel::LightParams::directional) lp.position = light_point;
    return incidence_of(lp, p, math);
}

LightIncidence light_incidence(const Light& light, Vec3 p, MathMode math) {
    return incidence_of(kernel::light_params(light), p, math);
}

const LightColor& light_color(const Light& light) {
    return std::visit([](const auto& l) -> const LightColor& { return l.color; }, light);
}

float light_radius(const Light& light) {
    return std::visit(Overload{[](const DirectionalLight&) { return 0.0f; }, [](const auto& l) { return l.radius; }},
                      light);
}

Vec3 light_position(const Light& light) {
    return std::visit(
        Overload{[](const DirectionalLight&) { return Vec3{}; }, [](const auto& l) { return l.position; }}, light);
}

void add_light_ambient(ShadingTerms& t, const Material& m, const LightColor& c, const LightIncidence& inc,
                       LightingEquation eq) {
    kernel::V3<float> a{t.ambient.x, t.ambient.y, t.ambient.z};
    kernel::ambient(a, kernel::light_terms(m, c).ambient, inc.attenuation, inc.spot, eq);
    t.ambient = {a.x, a.y, a.z};
}

void add_light_direct(ShadingTerms& t, const Material& m, const LightColor& c, const LightIncidence& inc, Vec3 n,
                      Vec3 v, float weight, MathMode math) {
    const float scale = inc.attenuation * inc.spot * weight;
    const float n_dot_l = lambert(n, inc.l);
    if (n_dot_l <= 0 || scale == 0) return;
    if (m.model == ReflectionModel::pbr) {
        // glTF BRDF (appendix B): f = (1 - metallic)(1 - F) base / pi + F D V, F Schlick with
        // F0 = lerp(0.04, base, metallic) at v.h (0.04 from ior 1.5, times specular_weight). Scaled by pi so that a
        // white diffuse pbr surface matches the lecture's Lambert term kd max(n.l, 0) under the same light
        // (theory.md#pbr).
        const Vec3 h = normalize(inc.l + v);
        const float n_dot_v = std::max(dot(n, v), 1e-4f), n_dot_h = std::max(dot(n, h), 0.0f);
        const float v_dot_h = std::max(dot(v, h), 0.0f);
        const float alpha = pbr_alpha(m);
        const float dielectric_f0 = pbr_dielectric_f0(m);
        const Rgb f0 = pbr_f0(m);
        const Rgb F{fresnel_schlick(v_dot_h, f0.x), fresnel_schlick(v_dot_h, f0.y), fresnel_schlick(v_dot_h, f0.z)};
        const float f_d = fresnel_schlick(v_dot_h, dielectric_f0);
        t.diffuse += m.base_color * c.diffuse * ((1 - m.metallic) * (1 - f_d) * scale * n_dot_l);
        t.specular +=
            F * c.specular *
            (ggx_distribution(n_dot_h, alpha) * smith_ggx_visibility(n_dot_l, n_dot_v, alpha) * kPi * scale * n_dot_l);
        return;
    }
    // The classic models: the equations shared with the batch kernels (lighting_kernel.h).
    const kernel::Direct<float> d = kernel::direct<float>(m, kernel::light_terms(m, c), {inc.l.x, inc.l.y, inc.l.z},
                                                          scale, {n.x, n.y, n.z}, {v.x, v.y, v.z}, math);
    t.diffuse += Rgb{d.diffuse.x, d.diffuse.y, d.diffuse.z};
    Rgb spec{d.specular.x, d.specular.y, d.specular.z};
    if (m.fresnel_specular && m.model != ReflectionModel::lambert) {
        const Vec3 h = normalize(inc.l + v);
        spec *= fresnel_reflectance(m, std::max(dot(h, v), 0.0f), true);
    }
    t.specular += spec;
}

Material convert_model(const Material& m, ReflectionModel to) {
    Material r = m;
    r.model = to;
    const bool from_pbr = m.model == ReflectionModel::pbr, to_pbr = to == ReflectionModel::pbr;
    if (from_pbr && !to_pbr) {
        r.diffuse = r.ambient = m.base_color * (1 - m.metallic);
        r.specular =
            to == ReflectionModel::lambert ? Rgb{0, 0, 0} : lerp(Rgb{0.04f, 0.04f, 0.04f}, m.base_color, m.metallic);
        r.shininess = std::max(ggx_blinn_exponent(pbr_alpha(m)), 1.0f);
    } else if (!from_pbr && to_pbr) {
        r.base_color = min(m.diffuse + m.specular, Rgb{1, 1, 1});
        r.metallic = 0;
        // Inverse of shininess = 2 / alpha^2 - 2, alpha = roughness^2.
        r.roughness = std::clamp(std::pow(2 / (std::max(m.shininess, 0.0f) + 2), 0.25f), 0.0f, 1.0f);
    }
    return r;
}

ShadingTerms shade_terms(const Material& m, Vec3 p, Vec3 n, Vec3 v, const LightingEnvironment& env) {
    ShadingTerms t{m.emission, m.ambient * env.ambient, {}, {}};
    for (const Light& light : env.lights) {
        const LightIncidence inc = light_incidence(light, p, env.math);
        const LightColor& c = light_color(light);
        add_light_ambient(t, m, c, inc, env.equation);
        add_light_direct(t, m, c, inc, n, v, 1.0f, env.math);
    }
    return t;
}

} // namespace shade
