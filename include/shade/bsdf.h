// The BSDF of a material at a surface point, for the path tracer (docs/pathtracer.md,
// theory.md#bsdfs): each lobe with `eval`, `sample` and `pdf`, energy-conserving. Smooth lobes:
// Lambert kd / pi, the normalised Phong and Blinn-Phong lobes, the glTF metallic-roughness BRDF
// (GGX sampled by its visible normals). Delta lobes: the material's mirror reflection and Snell
// refraction, weighted by its Fresnel mode exactly as the Whitted tracer weights them.
#pragma once

#include <optional>

#include "shade/sampling.h"
#include "shade/shading.h"

namespace shade {

/// One sampled direction.
struct BsdfSample {
    Vec3 wi;            ///< unit, world space, pointing away from the surface
    Rgb weight;         ///< f cos(theta_i) / pdf for smooth lobes; the lobe's weight / its probability for delta lobes
    float pdf = 0;      ///< solid-angle density of the smooth lobes at wi (0 for a delta sample)
    bool delta = false; ///< from a mirror or refraction lobe
    bool transmission = false; ///< wi is on the other side of the surface
};

/// The BSDF for one outgoing direction at one point.
class Bsdf {
  public:
    /// `m` with its textures applied; `n` unit shading normal and `ng` unit geometric normal,
    /// both on the side of `wo` (unit, towards the viewer); `front`: wo is on the side the
    /// surface's normal faces (the outside, for refraction).
    Bsdf(const Material& m, Vec3 n, Vec3 ng, Vec3 wo, bool front);

    /// The smooth lobes' f(wo, wi) in 1/sr (delta lobes are not included); 0 when wi is below
    /// the surface (by either normal).
    Rgb eval(Vec3 wi) const;
    /// The solid-angle density with which `sample` returns wi from a smooth lobe.
    float pdf(Vec3 wi) const;
    /// A direction from `u_lobe` (which lobe) and `u` (where in it), all in [0, 1); nothing
    /// when the material absorbs everything or the sample falls below the surface.
    std::optional<BsdfSample> sample(float u_lobe, Vec2 u) const;

    /// Whether any smooth lobe exists (light sampling is useful only then).
    bool has_smooth() const { return m_p_diffuse + m_p_glossy > 0; }

    /// The factor (<= 1) a classic material is scaled by so that kd + ks + its mirror and
    /// refraction weights reflect no more than arrives (theory.md#normalised-lobes).
    static float energy_scale(const Material& m);

  private:
    const Material& m_m;
    Frame m_frame;
    Vec3 m_ng, m_wo;
    bool m_front;
    float m_scale = 1;
    float m_alpha = 1;          // GGX alpha (pbr)
    float m_diffuse_weight = 1; // pbr: 1 - F(n.v) of the dielectric coat
    Rgb m_kd, m_ks;             // scaled classic coefficients, or the pbr ones
    Rgb m_w_mirror{0, 0, 0}, m_w_transmit{0, 0, 0};
    std::optional<Vec3> m_refracted;
    float m_p_diffuse = 0, m_p_glossy = 0, m_p_mirror = 0, m_p_transmit = 0; // lobe probabilities, sum 1

    float glossy_pdf(Vec3 wi) const;
    Rgb glossy_eval(Vec3 wi) const;
};

/// The GGX (Trowbridge-Reitz) visible-normal sample (Heitz 2018, "Sampling the GGX distribution
/// of visible normals") for `wo` in the local frame (+z normal), isotropic `alpha`.
Vec3 sample_ggx_visible_normal(Vec3 wo, float alpha, Vec2 u);
/// Smith's masking G1 for GGX.
float smith_g1_ggx(float cos_theta, float alpha);

} // namespace shade
