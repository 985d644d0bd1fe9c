// The shading core: every equation of the lecture's local reflection model, once, as pure
// functions on values, plus the light and material structs they read. The rasterizer, the
// tests and (later) the ray tracer call exactly these functions. docs/theory.md gives each
// equation with its notation and source; the comments here point there.
#pragma once

#include <cmath>
#include <span>
#include <string>
#include <variant>

#include "shade/color.h"
#include "shade/math.h"

namespace shade {

// ---------------------------------------------------------------------------------------------
// Materials
// ---------------------------------------------------------------------------------------------

/// The specular lobe of the local reflection model (theory.md#reflection-models).
enum class ReflectionModel {
    lambert,     ///< diffuse only: no specular term
    phong,       ///< Phong 1975: ks (r.v)^shininess
    blinn_phong, ///< Blinn 1977: ks (n.h)^shininess
};

/// Which lighting equation sums the terms (theory.md#lighting-equations).
enum class LightingEquation {
    lecture, ///< the lecture's: e + ka La + sum_k [ka La_k + att spot (diffuse + specular)]
    opengl,  ///< OpenGL 2.1 spec section 2.14.1, term for term (per-light ambient inside att and spot)
};

/// A surface material of the lecture's model. All colours are linear RGB reflectances in
/// [0, 1] (emission is a radiance, >= 0, unbounded).
struct Material {
    std::string name = "default";
    ReflectionModel model = ReflectionModel::blinn_phong;
    Rgb emission{0, 0, 0};         ///< emitted radiance, ke
    Rgb ambient{0.8f, 0.8f, 0.8f}; ///< ka; the loader defaults it to `diffuse`
    Rgb diffuse{0.8f, 0.8f, 0.8f}; ///< kd
    Rgb specular{0, 0, 0};         ///< ks
    float shininess = 32;          ///< the exponent alpha, >= 0
};

// ---------------------------------------------------------------------------------------------
// Lights
// ---------------------------------------------------------------------------------------------

/// The lecture's 9 coefficients of a light: its ambient, diffuse and specular intensities
/// (La, Ld, Ls). Unitless by default (docs/conventions.md#units).
struct LightColor {
    Rgb ambient{0, 0, 0};
    Rgb diffuse{1, 1, 1};
    Rgb specular{1, 1, 1};
};

/// Distance attenuation 1 / (kc + kl d + kq d^2); the default is the inverse-square law.
struct Attenuation {
    float constant = 0;  ///< kc >= 0
    float linear = 0;    ///< kl >= 0
    float quadratic = 1; ///< kq >= 0; kc + kl + kq > 0
};

/// A light infinitely far away: constant direction, no attenuation.
struct DirectionalLight {
    Vec3 direction{0, -1, 0}; ///< unit direction the light travels (from the light to the scene)
    LightColor color;
};

/// An ideal point source emitting the same intensity in all directions.
struct PointLight {
    Vec3 position{0, 0, 0};
    Attenuation attenuation;
    LightColor color;
};

/// A point source restricted to a cone: cut-off angle and cos^exponent falloff.
struct SpotLight {
    Vec3 position{0, 0, 0};
    Vec3 direction{0, -1, 0};   ///< unit axis of the cone
    float cutoff = radians(45); ///< half-angle of the cone, radians, in [0, pi/2]
    float exponent = 0;         ///< falloff exponent alpha >= 0
    Attenuation attenuation;
    LightColor color;
};

/// Every light type; dispatched in `light_incidence` only.
using Light = std::variant<DirectionalLight, PointLight, SpotLight>;

// ---------------------------------------------------------------------------------------------
// The equations
// ---------------------------------------------------------------------------------------------

/// Perfect specular direction r = -i + 2 (i.n) n (lecture, "Perfect Specular Direction").
/// `i` points away from the surface, `n` is unit; |r| = |i|.
constexpr Vec3 reflect(Vec3 i, Vec3 n) { return -i + 2 * dot(i, n) * n; }

/// Distance attenuation f_dist(d) = 1 / (kc + kl d + kq d^2) (lecture, "Point Light").
/// Returns 0 if the denominator is not positive (an invalid attenuation never adds light).
inline float distance_attenuation(const Attenuation& a, float d) {
    const float denom = a.constant + a.linear * d + a.quadratic * d * d;
    return denom > 0 ? 1.0f / denom : 0.0f;
}

/// Spotlight factor (lecture, "Spotlight"): (cos theta_s)^alpha inside the cone, 0 outside,
/// where cos theta_s is the cosine between the cone axis and the direction from the light to
/// the point. A point exactly on the cut-off is inside (theta_s <= theta_u).
inline float spot_factor(float cos_theta_s, float cos_cutoff, float exponent) {
    if (cos_theta_s < cos_cutoff) return 0.0f;
    return std::pow(std::max(cos_theta_s, 0.0f), exponent);
}

/// Lambert's cosine law: max(n.l, 0) (lecture, "Lambertian Diffuse Model"). Unit vectors.
inline float lambert(Vec3 n, Vec3 l) { return std::max(dot(n, l), 0.0f); }

/// Phong specular lobe max(r.v, 0)^alpha with r the mirror of l about n (Phong 1975).
inline float phong_lobe(Vec3 n, Vec3 l, Vec3 v, float alpha) {
    return std::pow(std::max(dot(reflect(l, n), v), 0.0f), alpha);
}

/// Blinn-Phong specular lobe max(n.h, 0)^alpha, h = (l + v) / |l + v| (Blinn 1977). When l and
/// v are opposite, h is undefined and the lobe is 0.
inline float blinn_phong_lobe(Vec3 n, Vec3 l, Vec3 v, float alpha) {
    const Vec3 h = normalize(l + v);
    if (dot(h, h) == 0) return 0.0f;
    return std::pow(std::max(dot(n, h), 0.0f), alpha);
}

/// The specular lobe of `model` (0 for lambert).
inline float specular_lobe(ReflectionModel model, Vec3 n, Vec3 l, Vec3 v, float alpha) {
    switch (model) {
    case ReflectionModel::phong:
        return phong_lobe(n, l, v, alpha);
    case ReflectionModel::blinn_phong:
        return blinn_phong_lobe(n, l, v, alpha);
    case ReflectionModel::lambert:
        break;
    }
    return 0.0f;
}

/// How one light reaches a point: unit direction to the light, distance, and the two scalar
/// factors that scale its intensity there.
struct LightIncidence {
    Vec3 l;                    ///< unit vector from the point towards the light
    float distance = INFINITY; ///< to the light; infinite for directional lights
    float attenuation = 1;     ///< distance_attenuation (1 for directional lights)
    float spot = 1;            ///< spot_factor (1 for non-spot lights)
};

/// Direction, distance, attenuation and spot factor of `light` at point `p` (world space).
LightIncidence light_incidence(const Light& light, Vec3 p);

/// The light's ambient/diffuse/specular intensities.
const LightColor& light_color(const Light& light);

/// The four terms of the basic shading model (lecture, "Basic Shading Model"), kept apart so
/// they can be inspected; `total()` is the surface colour.
struct ShadingTerms {
    Rgb emission, ambient, diffuse, specular;
    Rgb total() const { return emission + ambient + diffuse + specular; }
};

/// What the lighting equations need besides the surface: the global ambient and the lights.
struct LightingEnvironment {
    Rgb ambient{0, 0, 0}; ///< global ambient light La
    std::span<const Light> lights;
    LightingEquation equation = LightingEquation::lecture;
};

/// The local reflection model at a point: `p` world position, `n` unit shading normal facing
/// the viewer's side as the caller decides, `v` unit vector towards the viewer.
/// Specular is added only where n.l > 0, in both equations (theory.md#lighting-equations).
ShadingTerms shade_terms(const Material& m, Vec3 p, Vec3 n, Vec3 v, const LightingEnvironment& env);

/// The surface colour: `shade_terms(...).total()`.
inline Rgb surface_color(const Material& m, Vec3 p, Vec3 n, Vec3 v, const LightingEnvironment& env) {
    return shade_terms(m, p, n, v, env).total();
}

} // namespace shade
