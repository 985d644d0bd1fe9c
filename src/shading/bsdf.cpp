// The path tracer's BSDFs (include/shade/bsdf.h, docs/theory.md#bsdfs): the material's smooth
// lobes (Lambert, normalised Phong / Blinn-Phong, or the glTF BRDF) and its delta lobes (mirror
// and refraction), one lobe chosen per sample with probability proportional to its albedo
// estimate. The smooth lobes' pdf is the mixture density, so one-sample MIS over the lobes and
// MIS against light sampling both use the true density of the direction.
#include "shade/bsdf.h"

namespace shade {

namespace {
Rgb schlick(float cos_i, Rgb f0) {
    return {fresnel_schlick(cos_i, f0.x), fresnel_schlick(cos_i, f0.y), fresnel_schlick(cos_i, f0.z)};
}
bool conductor(const Material& m) {
    return m.fresnel == FresnelMode::conductor || m.fresnel == FresnelMode::conductor_approx;
}
// An upper bound of the delta lobes' albedo: with a Fresnel split R F + T (1 - F) <= max(R, T);
// with constant weights R + T.
float delta_bound(const Material& m) {
    const Rgb t = conductor(m) ? Rgb{0, 0, 0} : m.transmission;
    if (m.fresnel == FresnelMode::none) return max_component(m.reflection + t);
    return max_component(max(m.reflection, t));
}
float smooth_bound(const Material& m) {
    if (m.model == ReflectionModel::pbr) return 1;
    return max_component(m.diffuse + (m.model == ReflectionModel::lambert ? Rgb{0, 0, 0} : m.specular));
}
} // namespace

float Bsdf::energy_scale(const Material& m) {
    const float smooth = smooth_bound(m), delta = std::min(delta_bound(m), 1.0f);
    if (smooth <= 0 || smooth + delta <= 1) return 1;
    return std::max(0.0f, 1 - delta) / smooth;
}

Bsdf::Bsdf(const Material& m, Vec3 n, Vec3 ng, Vec3 wo, bool front)
    : m_m(m), m_frame(n), m_ng(ng), m_wo(wo), m_front(front) {
    m_scale = energy_scale(m);
    const float cos_o = std::max(dot(n, wo), 0.0f);
    float w_diffuse = 0, w_glossy = 0;
    if (m.model == ReflectionModel::pbr) {
        m_alpha = pbr_alpha(m);
        m_ks = pbr_f0(m);
        m_kd = m.base_color * (1 - m.metallic);
        m_diffuse_weight = 1 - fresnel_schlick(cos_o, pbr_dielectric_f0(m));
        w_diffuse = luminance(m_kd) * m_diffuse_weight * m_scale;
        w_glossy = luminance(schlick(cos_o, m_ks)) * m_scale;
    } else {
        m_kd = m.diffuse * m_scale;
        m_ks = m.model == ReflectionModel::lambert ? Rgb{0, 0, 0} : m.specular * m_scale;
        w_diffuse = luminance(m_kd);
        w_glossy = luminance(m_ks);
    }
    // Delta lobes, weighted as in the Whitted tracer (raytracer.md#recursion).
    const float delta = delta_bound(m);
    const float delta_scale = delta > 1 ? 1 / delta : 1.0f;
    const Rgb f = fresnel_reflectance(m, cos_o, front);
    m_w_mirror = m.reflection * f * delta_scale;
    if (!conductor(m) && max_component(m.transmission) > 0) {
        m_refracted = refract(wo, n, front ? m.ior : 1 / m.ior);
        if (m_refracted)
            m_w_transmit =
                (m.fresnel == FresnelMode::none ? m.transmission : m.transmission * (Rgb{1, 1, 1} - f)) * delta_scale;
    }
    const float w_mirror = luminance(m_w_mirror), w_transmit = m_refracted ? luminance(m_w_transmit) : 0.0f;
    const float total = w_diffuse + w_glossy + w_mirror + w_transmit;
    if (total > 0) {
        m_p_diffuse = w_diffuse / total;
        m_p_glossy = w_glossy / total;
        m_p_mirror = w_mirror / total;
        m_p_transmit = w_transmit / total;
    }
}

Rgb Bsdf::glossy_eval(Vec3 wi) const {
    const Vec3 n = m_frame.n;
    if (m_m.model == ReflectionModel::pbr) {
        const Vec3 h = normalize(wi + m_wo);
        const float n_dot_l = dot(n, wi), n_dot_v = std::max(dot(n, m_wo), 1e-4f);
        const float v_dot_h = std::max(dot(m_wo, h), 0.0f);
        return schlick(v_dot_h, m_ks) *
               (ggx_distribution(std::max(dot(n, h), 0.0f), m_alpha) * smith_ggx_visibility(n_dot_l, n_dot_v, m_alpha));
    }
    const float lobe = specular_lobe(m_m.model, n, wi, m_wo, m_m.shininess);
    return m_ks * (specular_normalization(m_m.model, m_m.shininess) * lobe);
}

Rgb Bsdf::eval(Vec3 wi) const {
    const Vec3 n = m_frame.n;
    if (dot(wi, n) <= 0 || dot(wi, m_ng) <= 0 || !has_smooth()) return {0, 0, 0};
    Rgb f{0, 0, 0};
    if (m_m.model == ReflectionModel::pbr) {
        // The diffuse layer under the dielectric coat. glTF's appendix B weights it by 1 - F(v.h),
        // which with the GGX coat reflects up to 1.3x what arrives at grazing views; the path
        // tracer weights it by 1 - F(n.v), the light the coat lets in at this view, which keeps
        // the albedo <= 1 (theory.md#bsdfs; the same at normal incidence).
        f = m_kd * (m_diffuse_weight / kPi) + glossy_eval(wi);
        return f * m_scale;
    }
    f = m_kd / kPi;
    if (m_p_glossy > 0) f += glossy_eval(wi);
    return f;
}

float Bsdf::glossy_pdf(Vec3 wi) const {
    const Vec3 n = m_frame.n;
    switch (m_m.model) {
    case ReflectionModel::phong:
        return cosine_power_pdf(dot(reflect(m_wo, n), wi), m_m.shininess);
    case ReflectionModel::blinn_phong: {
        const Vec3 h = normalize(wi + m_wo);
        const float v_dot_h = dot(m_wo, h);
        if (v_dot_h <= 0) return 0;
        return cosine_power_pdf(dot(n, h), m_m.shininess) / (4 * v_dot_h);
    }
    case ReflectionModel::pbr: {
        const Vec3 h = normalize(wi + m_wo);
        const float cos_o = dot(n, m_wo);
        if (cos_o <= 0 || dot(m_wo, h) <= 0) return 0;
        // Visible normals: D_v(h) = G1(wo) max(wo.h, 0) D(h) / cos_o; pdf(wi) = D_v(h) / (4 wo.h).
        return smith_g1_ggx(cos_o, m_alpha) * ggx_distribution(std::max(dot(n, h), 0.0f), m_alpha) / (4 * cos_o);
    }
    case ReflectionModel::lambert:
        break;
    }
    return 0;
}

float Bsdf::pdf(Vec3 wi) const {
    const Vec3 n = m_frame.n;
    if (dot(wi, n) <= 0 || dot(wi, m_ng) <= 0) return 0;
    float p = 0;
    if (m_p_diffuse > 0) p += m_p_diffuse * cosine_hemisphere_pdf(dot(n, wi));
    if (m_p_glossy > 0) p += m_p_glossy * glossy_pdf(wi);
    return p;
}

std::optional<BsdfSample> Bsdf::sample(float u_lobe, Vec2 u) const {
    const Vec3 n = m_frame.n;
    if (u_lobe < m_p_mirror) {
        const Vec3 r = normalize(reflect(m_wo, n));
        if (dot(r, m_ng) <= 0) return std::nullopt;
        return BsdfSample{r, m_w_mirror / m_p_mirror, 0, true, false};
    }
    u_lobe -= m_p_mirror;
    if (u_lobe < m_p_transmit) {
        if (dot(*m_refracted, m_ng) >= 0) return std::nullopt;
        return BsdfSample{*m_refracted, m_w_transmit / m_p_transmit, 0, true, true};
    }
    u_lobe -= m_p_transmit;
    if (!has_smooth()) return std::nullopt;
    Vec3 wi;
    if (u_lobe < m_p_diffuse) {
        wi = m_frame.to_world(sample_cosine_hemisphere(u));
    } else {
        switch (m_m.model) {
        case ReflectionModel::phong: {
            const Frame lobe(normalize(reflect(m_wo, n)));
            wi = lobe.to_world(sample_cosine_power(u, m_m.shininess));
            break;
        }
        case ReflectionModel::blinn_phong: {
            const Vec3 h = m_frame.to_world(sample_cosine_power(u, m_m.shininess));
            wi = reflect(m_wo, h);
            break;
        }
        case ReflectionModel::pbr: {
            const Vec3 h = m_frame.to_world(sample_ggx_visible_normal(m_frame.to_local(m_wo), m_alpha, u));
            wi = reflect(m_wo, h);
            break;
        }
        case ReflectionModel::lambert:
            return std::nullopt;
        }
        wi = normalize(wi);
    }
    const float p = pdf(wi);
    if (!(p > 0)) return std::nullopt;
    const Rgb f = eval(wi);
    return BsdfSample{wi, f * (dot(n, wi) / p), p, false, false};
}

float smith_g1_ggx(float cos_theta, float alpha) {
    const float a2 = alpha * alpha;
    return 2 * cos_theta / (cos_theta + std::sqrt(a2 + (1 - a2) * cos_theta * cos_theta));
}

Vec3 sample_ggx_visible_normal(Vec3 wo, float alpha, Vec2 u) {
    // Stretch the view direction to the hemisphere configuration (alpha = 1).
    const Vec3 vh = normalize(Vec3{alpha * wo.x, alpha * wo.y, wo.z});
    // An orthonormal basis around it.
    const float len2 = vh.x * vh.x + vh.y * vh.y;
    const Vec3 t1 = len2 > 0 ? Vec3{-vh.y, vh.x, 0} / std::sqrt(len2) : Vec3{1, 0, 0};
    const Vec3 t2 = cross(vh, t1);
    // A point on the projected disc, warped to the visible half.
    const float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
    const float p1 = r * std::cos(phi);
    float p2 = r * std::sin(phi);
    const float s = 0.5f * (1 + vh.z);
    p2 = (1 - s) * std::sqrt(std::max(0.0f, 1 - p1 * p1)) + s * p2;
    const Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1 - p1 * p1 - p2 * p2));
    // Unstretch.
    return normalize(Vec3{alpha * nh.x, alpha * nh.y, std::max(0.0f, nh.z)});
}

} // namespace shade
