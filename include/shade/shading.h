// The shading core: every equation of the lecture's local reflection model, once, as pure
// functions on values, plus the light and material structs they read. The rasterizer, the
// tests and (later) the ray tracer call exactly these functions. docs/theory.md gives each
// equation with its notation and source; the comments here point there.
#pragma once

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "shade/color.h"
#include "shade/math.h"
#include "shade/texture.h"

namespace shade {

// ---------------------------------------------------------------------------------------------
// Materials
// ---------------------------------------------------------------------------------------------

/// The specular lobe of the local reflection model (theory.md#reflection-models).
enum class ReflectionModel {
    lambert,     ///< diffuse only: no specular term
    phong,       ///< Phong 1975: ks (r.v)^shininess
    blinn_phong, ///< Blinn 1977: ks (n.h)^shininess
    pbr,         ///< glTF 2.0 metallic-roughness BRDF (spec appendix B): GGX, Smith, Schlick mix
};
inline constexpr std::string_view kReflectionModelNames[] = {"lambert", "phong", "blinn-phong", "pbr"};

/// Which lighting equation sums the terms (theory.md#lighting-equations).
enum class LightingEquation {
    lecture, ///< the lecture's: e + ka La + sum_k [ka La_k + att spot (diffuse + specular)]
    opengl,  ///< OpenGL 2.1 spec section 2.14.1, term for term (per-light ambient inside att and spot)
};

/// Which pow the lighting equations use for the specular lobes and the spot falloff
/// (docs/theory.md#fast-math): `fast` is shade's own (square and multiply for integer exponents,
/// exp2(y log2 x) otherwise), with the error bounds documented there; `exact` is the C library's
/// std::pow, the reference (e.g. for checking a GPU shader against). Vectors are normalised alike
/// in both: std::sqrt and a division, as shade::normalize.
enum class MathMode { fast, exact };
inline constexpr std::string_view kMathNames[] = {"fast", "exact"};

/// How a material's mirror and refraction weights depend on the angle (theory.md#fresnel).
enum class FresnelMode {
    none,             ///< constant weights: reflection and transmission as given
    schlick,          ///< Schlick 1994 with `f0` (or F0 from `ior`)
    dielectric,       ///< exact unpolarised Fresnel for a dielectric of index `ior`
    conductor,        ///< exact Fresnel for a conductor of complex index eta + i k (per channel)
    conductor_approx, ///< the lecture's closed form for conductors (large eta^2 + k^2)
};

/// A surface material of the lecture's model. All colours are linear RGB reflectances in
/// [0, 1] (emission is a radiance, >= 0, unbounded).
struct Material {
    std::string name = "default";
    ReflectionModel model = ReflectionModel::blinn_phong;
    Rgb emission{0, 0, 0};           ///< emitted radiance, ke, leaving the front side (see two_sided_emission)
    bool two_sided_emission = false; ///< emission leaves both sides, not only the side the normal faces
    Rgb ambient{0.8f, 0.8f, 0.8f};   ///< ka; the loader defaults it to `diffuse`
    Rgb diffuse{0.8f, 0.8f, 0.8f};   ///< kd
    Rgb specular{0, 0, 0};           ///< ks
    float shininess = 32;            ///< the exponent alpha, >= 0
    /// The energy-normalised lobe (theory.md#normalised-lobes): the specular term is multiplied
    /// by (alpha + 2) / 2 n.l (Phong) or (alpha + 2)(alpha + 4) / (8 (2^(-alpha/2) + alpha)) n.l
    /// (Blinn-Phong), pi times the normalised BRDF. The path tracer always uses these lobes.
    bool normalized = false;

    // Optics (ray tracer; the rasterizer uses `reflection` for environment-map reflection).
    Rgb reflection{0, 0, 0};   ///< mirror weight, [0, 1] per channel
    Rgb transmission{0, 0, 0}; ///< refraction weight, [0, 1] per channel (not for conductors)
    float ior = 1.5f;          ///< index of refraction of the inside (outside is 1), > 0
    Rgb absorption{0, 0, 0};   ///< Beer-Lambert coefficient per unit length inside, >= 0
    FresnelMode fresnel = FresnelMode::none;
    std::optional<Rgb> f0;         ///< Schlick's normal-incidence reflectance; default from `ior`
    Rgb eta{1, 1, 1};              ///< conductor: real part of the complex index, per channel
    Rgb k{0, 0, 0};                ///< conductor: imaginary part (extinction), per channel
    bool fresnel_specular = false; ///< weight the local specular highlight by F(h.v)

    // Physically based (model pbr, glTF metallic-roughness); the classic fields are ignored by it.
    Rgb base_color{0.8f, 0.8f, 0.8f}; ///< linear, [0, 1]
    float metallic = 0;               ///< [0, 1]
    float roughness = 0.5f;           ///< perceptual roughness, [0, 1]; GGX alpha = roughness^2
    float specular_weight = 1;        ///< scales the dielectric F0 = ((ior - 1) / (ior + 1))^2 (KHR_materials_specular)

    // Textures (from model files; theory.md#textures): each multiplies the factor it names.
    TextureRef color_map;              ///< RGB x diffuse and ambient (classic) or base_color (pbr); A x opacity
    TextureRef specular_map;           ///< RGB x specular (classic)
    TextureRef shininess_map;          ///< R x shininess (classic; OBJ map_Ns)
    TextureRef emission_map;           ///< RGB x emission
    TextureRef metallic_roughness_map; ///< pbr: G x roughness, B x metallic (glTF)
    TextureRef opacity_map;            ///< R x opacity (OBJ map_d)
    TextureRef normal_map;             ///< tangent-space normals, glTF convention (+x along u, +y up)
    float normal_scale = 1;            ///< scales the normal map's x and y
    float opacity = 1;                 ///< alpha factor, [0, 1]
    bool alpha_mask = false;           ///< where alpha < alpha_cutoff the surface is a hole (glTF MASK)
    float alpha_cutoff = 0.5f;
};

/// Whether a material has any texture to apply.
inline bool has_textures(const Material& m) {
    return m.color_map || m.specular_map || m.shininess_map || m.emission_map || m.metallic_roughness_map ||
           m.opacity_map || m.normal_map;
}

/// The material at texture coordinates `uv`, mip level `lod`: every texture applied to its
/// factor, none left (theory.md#textures).
Material textured(const Material& m, Vec2 uv, float lod);

/// The material's alpha (opacity x colour-map alpha x opacity map) at `uv`.
float material_alpha(const Material& m, Vec2 uv, float lod);

/// A triangle's tangent frame for normal maps: unit tangent along +u (orthogonal to nothing yet)
/// and the sign that makes the bitangent cross(n, t) * sign point along -v (texture "up").
struct TangentFrame {
    Vec3 tangent;
    float sign = 1;
};
/// From positions and texture coordinates (Lengyel 2001); a zero tangent when the uvs are degenerate.
TangentFrame triangle_tangent(Vec3 p0, Vec3 p1, Vec3 p2, Vec2 uv0, Vec2 uv1, Vec2 uv2);

/// The shading normal `n` perturbed by the material's normal map at `uv` in the frame `f`.
Vec3 perturb_normal(const Material& m, Vec2 uv, float lod, Vec3 n, const TangentFrame& f);

/// `m` as another reflection model, with the documented mapping (theory.md#pbr): pbr ->
/// classic takes kd = base (1 - metallic), ks = lerp(0.04, base, metallic) and the Blinn exponent
/// 2 / alpha^2 - 2; classic -> pbr takes base = kd + ks (clamped), metallic 0 and the roughness of
/// that exponent. Between classic models only `model` changes.
Material convert_model(const Material& m, ReflectionModel to);

/// A measured metal: per-channel complex index of refraction eta + i k derived from spectral
/// tables (theory.md#measured-metals, tools/derive_metals.py).
struct MeasuredMetal {
    const char* name;   ///< "gold", "silver", "copper", "aluminium", "chromium", "brass"
    const char* symbol; ///< "Au", ...
    Rgb eta, k;
};
/// The measured metals shade knows.
std::span<const MeasuredMetal> measured_metals();
/// The metal called `name` (its name or chemical symbol, any case), or nullptr.
const MeasuredMetal* find_metal(std::string_view name);

// ---------------------------------------------------------------------------------------------
// Lights
// ---------------------------------------------------------------------------------------------

struct EnvironmentImage;
namespace detail {
struct PrefilteredMaps;
/// The prefiltered lighting of one environment image, made on first use and kept with the
/// image (EnvironmentLighting). A copy of the image starts without it: its texels may change.
class PrefilterCache {
  public:
    PrefilterCache() = default;
    PrefilterCache(const PrefilterCache&) {}
    PrefilterCache& operator=(const PrefilterCache&) {
        std::lock_guard lock(m_mutex);
        m_maps.reset();
        return *this;
    }
    /// The maps of `image` (the image that holds this cache), computed once.
    std::shared_ptr<const PrefilteredMaps> get(const EnvironmentImage& image) const;

  private:
    mutable std::mutex m_mutex;
    mutable std::shared_ptr<const PrefilteredMaps> m_maps;
};
} // namespace detail

/// An equirectangular (latitude-longitude) image of linear radiance; row 0 is the zenith (+y).
/// Its texels must not change once it has lit a surface (the prefiltered maps are kept).
struct EnvironmentImage {
    int width = 0, height = 0;
    std::vector<Rgb> texels;            ///< row-major, width x height
    detail::PrefilterCache prefiltered; ///< irradiance and glossy maps, made on first use
};

/// An angle about +y (radians, counter-clockwise from above) with its cosine and sine, computed
/// once when it is set rather than at every lookup that turns a direction by it.
class RotationY {
  public:
    RotationY(float radians = 0) : m_radians(radians), m_cos(std::cos(radians)), m_sin(std::sin(radians)) {}
    operator float() const { return m_radians; } ///< the angle in radians
    float cos() const { return m_cos; }
    float sin() const { return m_sin; }

  private:
    float m_radians, m_cos, m_sin;
};

/// Light from infinitely far away in every direction (lecture, "Environment light map"): what
/// escaping rays see and what mirrors reflect. Black (the default) is no environment.
struct Environment {
    Rgb color{0, 0, 0};                            ///< uniform radiance, used when there is no image
    std::shared_ptr<const EnvironmentImage> image; ///< equirectangular radiance, or null
    float intensity = 1;                           ///< scales the radiance, >= 0
    RotationY rotation;                            ///< about +y, counter-clockwise from above (radians)
    /// The environment lights surfaces: the rasterizer with prefiltered maps, the Whitted tracer
    /// with shadow rays towards it (theory.md#environment-lighting). false keeps the lecture's use:
    /// background and mirror reflection only. The path tracer always lights with it.
    bool illuminate = true;
};

/// Radiance of the environment seen in unit direction `d` (pointing away from the scene).
/// Image lookup: u = 0.5 + atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi, bilinear, u wraps.
Rgb environment_radiance(const Environment& env, Vec3 d);

/// The equirectangular coordinates (u, v) in [0, 1]^2 of unit direction `r` in the image's frame
/// (before the environment's rotation), as environment_radiance maps them.
Vec2 environment_uv(Vec3 r);
/// The unit direction (image frame) at equirectangular coordinates `uv`; inverse of environment_uv.
Vec3 environment_direction(Vec2 uv);
/// `d` in the image's frame: the environment's rotation about +y undone.
Vec3 environment_to_image(const Environment& env, Vec3 d);
/// `r` from the image's frame back to the world: the environment's rotation applied.
Vec3 environment_from_image(const Environment& env, Vec3 r);

/// Mean radiance over the sphere of directions (solid-angle weighted).
Rgb environment_mean(const Environment& env);

/// Whether the environment gives any light (a black colour without an image gives none).
inline bool has_environment(const Environment& env) {
    return env.image != nullptr || (max_component(env.color) > 0 && env.intensity > 0);
}

/// Whether the environment lights surfaces in the rasterizer and the Whitted tracer (and the debug
/// views): it gives light and `illuminate` is on. The path tracer lights with any environment.
inline bool lights_surfaces(const Environment& env) { return env.illuminate && has_environment(env); }

/// The lecture's environment-map reflection (slide "Ambient Illumination"): the environment looked
/// up in the mirror direction of v, weighted by reflection x F(n.v). Used by the rasterizer, which
/// has no secondary rays; the ray tracer traces the mirror ray instead.
Rgb environment_reflection(const Material& m, const Environment& env, Vec3 n, Vec3 v);

/// The environment as a light for a renderer without secondary rays (theory.md#environment-lighting):
/// irradiance and prefiltered radiance, integrated numerically once per image (and kept with it)
/// and looked up per point. Cheap to construct after the first time for the same image.
class EnvironmentLighting {
  public:
    explicit EnvironmentLighting(const Environment& env);
    /// E(n) / pi for unit normal `n`: the radiance-weighted mean of max(n.w, 0) over the sphere, so
    /// that a Lambert surface of albedo kd reflects kd E(n) / pi (kd L in a uniform environment L).
    Rgb irradiance(Vec3 n) const;
    /// The radiance averaged over the normalised Phong lobe (e + 1) / (2 pi) max(r.w, 0)^e about
    /// unit direction `r` (the whole lobe, ignoring the surface's horizon), e >= 0.
    Rgb radiance(Vec3 r, float e) const;

  private:
    const Environment* m_env;
    std::shared_ptr<const detail::PrefilteredMaps> m_maps; // null: a uniform colour
};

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
    float radius = 0; ///< > 0: a spherical light with soft shadows (ray tracer)
};

/// A point source restricted to a cone: cut-off angle and cos^exponent falloff, and optionally
/// glTF's smooth fade from an inner cone to the cut-off.
struct SpotLight {
    Vec3 position{0, 0, 0};
    Vec3 direction{0, -1, 0};   ///< unit axis of the cone
    float cutoff = radians(45); ///< half-angle of the cone, radians, in [0, pi/2]
    float exponent = 0;         ///< falloff exponent alpha >= 0
    /// Half-angle where KHR_lights_punctual's fade begins, radians, in [0, cutoff]: the spot factor
    /// is multiplied by spot_cone_fade (theory.md#spot-cone-fade). None: a hard edge at the cut-off.
    std::optional<float> inner_cutoff;
    Attenuation attenuation;
    LightColor color;
    float radius = 0; ///< > 0: a spherical light with soft shadows (ray tracer)
};

/// Every light type; dispatched in `light_incidence` only.
using Light = std::variant<DirectionalLight, PointLight, SpotLight>;

// ---------------------------------------------------------------------------------------------
// The equations
// ---------------------------------------------------------------------------------------------

/// Perfect specular direction r = -i + 2 (i.n) n (lecture, "Perfect Specular Direction").
/// `i` points away from the surface, `n` is unit; |r| = |i|.
constexpr Vec3 reflect(Vec3 i, Vec3 n) { return -i + 2 * dot(i, n) * n; }

/// Snell refraction (lecture, "Snell's Law": eta_i sin(theta_i) = eta_t sin(theta_t)).
/// `wi` points away from the surface on the incident side, `n` is the unit normal on that same
/// side (dot(wi, n) >= 0), `eta` = eta_t / eta_i. Returns the unit transmitted direction (pointing
/// away from the surface on the other side), or nothing on total internal reflection.
inline std::optional<Vec3> refract(Vec3 wi, Vec3 n, float eta) {
    const float cos_i = dot(wi, n);
    const float sin2_t = std::max(0.0f, 1 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1) return std::nullopt;
    const float cos_t = std::sqrt(1 - sin2_t);
    return normalize(-wi / eta + (cos_i / eta - cos_t) * n);
}

/// Schlick 1994, "An inexpensive BRDF model for physically-based rendering":
/// F = F0 + (1 - F0)(1 - cos_i)^5, cos_i in [0, 1].
inline float fresnel_schlick(float cos_i, float f0) {
    const float m = std::clamp(1 - cos_i, 0.0f, 1.0f);
    const float m2 = m * m;
    return f0 + (1 - f0) * (m2 * m2 * m);
}
/// Normal-incidence reflectance of a dielectric interface: ((eta - 1) / (eta + 1))^2.
inline float schlick_f0(float eta) { return (eta - 1) * (eta - 1) / ((eta + 1) * (eta + 1)); }

/// The two Fresnel amplitude ratios of a dielectric interface (lecture, "Fresnel Reflectance"):
/// r_par = (eta_t cos_i - eta_i cos_t) / (eta_t cos_i + eta_i cos_t),
/// r_perp = (eta_i cos_i - eta_t cos_t) / (eta_i cos_i + eta_t cos_t),
/// for cos_i in [0, 1] and eta = eta_t / eta_i. On total internal reflection both are 1.
struct FresnelAmplitudes {
    float parallel, perpendicular;
};
FresnelAmplitudes fresnel_dielectric_amplitudes(float cos_i, float eta);

/// Exact unpolarised dielectric Fresnel reflectance F = (r_par^2 + r_perp^2) / 2. `cos_i` < 0
/// means the light arrives from the other side (then eta is inverted). eta = eta_t / eta_i > 0.
float fresnel_dielectric(float cos_i, float eta);

/// Exact Fresnel reflectance of a conductor with complex index eta + i k (pbrt-v4 FrComplex;
/// Born & Wolf, "Principles of Optics", 14.4), cos_i in [0, 1]. With k = 0 it equals
/// fresnel_dielectric; at normal incidence ((eta - 1)^2 + k^2) / ((eta + 1)^2 + k^2).
float fresnel_conductor(float cos_i, float eta, float k);

/// The lecture's closed form for conductors (slide "Fresnel Reflectance (Cont.)"):
/// r_par^2 = ((eta^2 + k^2) cos^2 - 2 eta cos + 1) / ((eta^2 + k^2) cos^2 + 2 eta cos + 1),
/// r_perp^2 = ((eta^2 + k^2) - 2 eta cos + cos^2) / ((eta^2 + k^2) + 2 eta cos + cos^2),
/// F = (r_par^2 + r_perp^2) / 2: the approximation for eta^2 + k^2 >> 1 (theory.md#fresnel).
float fresnel_conductor_approx(float cos_i, float eta, float k);

/// The Fresnel reflectance of a material for light arriving at cos_i (>= 0) on the side the
/// normal points to when `entering`, from inside otherwise. FresnelMode::none gives 1 (the
/// constant weights apply unchanged). Per RGB channel (conductors differ per channel).
Rgb fresnel_reflectance(const Material& m, float cos_i, bool entering);

/// Distance attenuation f_dist(d) = 1 / (kc + kl d + kq d^2) (lecture, "Point Light").
/// Returns 0 if the denominator is not positive (an invalid attenuation never adds light). With
/// the constant term alone it is 1 / kc for every d, infinite d included (no fall-off at all).
/// These scalar forms (for plots, the BSDF and tests) evaluate the renderers' own equations
/// (src/shading/lighting_kernel.h) with the C library's functions.
float distance_attenuation(const Attenuation& a, float d);

/// Spotlight factor (lecture, "Spotlight"): (cos theta_s)^alpha inside the cone, 0 outside,
/// where cos theta_s is the cosine between the cone axis and the direction from the light to
/// the point. A point exactly on the cut-off is inside (theta_s <= theta_u).
float spot_factor(float cos_theta_s, float cos_cutoff, float exponent);

/// KHR_lights_punctual's angular attenuation between the inner and the outer cone, as the
/// extension's reference implementation defines it: t = clamp((cos theta_s - cos_outer) /
/// max(0.001, cos_inner - cos_outer), 0, 1), fade = t^2 (1 inside the inner cone, 0 outside the
/// outer one; theory.md#spot-cone-fade).
float spot_cone_fade(float cos_theta_s, float cos_inner, float cos_outer);

/// Lambert's cosine law: max(n.l, 0) (lecture, "Lambertian Diffuse Model"). Unit vectors.
inline float lambert(Vec3 n, Vec3 l) { return std::max(dot(n, l), 0.0f); }

/// Phong specular lobe max(r.v, 0)^alpha with r the mirror of l about n (Phong 1975).
float phong_lobe(Vec3 n, Vec3 l, Vec3 v, float alpha);

/// Blinn-Phong specular lobe max(n.h, 0)^alpha, h = (l + v) / |l + v| (Blinn 1977). When l and
/// v are opposite, h is undefined and the lobe is 0.
float blinn_phong_lobe(Vec3 n, Vec3 l, Vec3 v, float alpha);

/// GGX (Trowbridge-Reitz) normal distribution D(h) = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)
/// (Walter et al. 2007, "Microfacet models for refraction through rough surfaces"); alpha > 0.
inline float ggx_distribution(float n_dot_h, float alpha) {
    const float a2 = alpha * alpha;
    const float d = n_dot_h * n_dot_h * (a2 - 1) + 1;
    return a2 / (kPi * d * d);
}

/// The height-correlated Smith visibility of the glTF BRDF, V = G / (4 |n.l| |n.v|)
/// (glTF 2.0 specification, appendix B.3.2; Heitz 2014).
inline float smith_ggx_visibility(float n_dot_l, float n_dot_v, float alpha) {
    const float a2 = alpha * alpha;
    const float gl = n_dot_l + std::sqrt(a2 + (1 - a2) * n_dot_l * n_dot_l);
    const float gv = n_dot_v + std::sqrt(a2 + (1 - a2) * n_dot_v * n_dot_v);
    return 1 / (gl * gv);
}

/// The factor N that makes the lecture's specular lobe an energy-conserving BRDF
/// f_s = ks N lobe (theory.md#normalised-lobes): Phong (r.l)^alpha with N = (alpha + 2) / (2 pi)
/// (Lafortune & Willems 1994, "Using the modified Phong reflectance model for physically based
/// rendering"); Blinn-Phong (n.h)^alpha with N = (alpha + 2)(alpha + 4) / (8 pi (2^(-alpha/2) +
/// alpha)) (Akenine-Moller et al., "Real-Time Rendering", 4th ed., 9.8). Either way the
/// directional albedo is ks at normal incidence and below it elsewhere. 0 for lambert and pbr.
inline float specular_normalization(ReflectionModel model, float alpha) {
    switch (model) {
    case ReflectionModel::phong:
        return (alpha + 2) / (2 * kPi);
    case ReflectionModel::blinn_phong:
        return (alpha + 2) * (alpha + 4) / (8 * kPi * (std::exp2(-alpha / 2) + alpha));
    case ReflectionModel::lambert:
    case ReflectionModel::pbr:
        break;
    }
    return 0.0f;
}

/// The pbr model's dielectric normal-incidence reflectance ((ior - 1) / (ior + 1))^2 x
/// specular_weight, at most 1 (0.04 for ior 1.5; theory.md#pbr).
inline float pbr_dielectric_f0(const Material& m) { return std::min(schlick_f0(m.ior) * m.specular_weight, 1.0f); }
/// The pbr model's F0: the dielectric one blended towards base_color by metallic (theory.md#pbr).
inline Rgb pbr_f0(const Material& m) { return lerp(Rgb{1, 1, 1} * pbr_dielectric_f0(m), m.base_color, m.metallic); }
/// The pbr model's GGX alpha: roughness^2 (glTF), at least 1e-3 (a smooth surface's lobe stays a
/// lobe, not a delta).
inline float pbr_alpha(const Material& m) { return std::max(m.roughness * m.roughness, 1e-3f); }
/// The Blinn-Phong exponent of the lobe closest to GGX of `alpha`, 2 / alpha^2 - 2 (Walter et al.
/// 2007, "Microfacet Models for Refraction through Rough Surfaces"); negative for alpha > 1.
inline float ggx_blinn_exponent(float alpha) { return 2 / (alpha * alpha) - 2; }

/// The specular lobe of `model` (0 for lambert and pbr, which add_light_direct evaluates whole).
inline float specular_lobe(ReflectionModel model, Vec3 n, Vec3 l, Vec3 v, float alpha) {
    switch (model) {
    case ReflectionModel::phong:
        return phong_lobe(n, l, v, alpha);
    case ReflectionModel::blinn_phong:
        return blinn_phong_lobe(n, l, v, alpha);
    case ReflectionModel::lambert:
    case ReflectionModel::pbr:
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

/// Direction, distance, attenuation and spot factor of `light` at point `p` (world space), with
/// the spot falloff's pow per `math`.
LightIncidence light_incidence(const Light& light, Vec3 p, MathMode math = MathMode::fast);
/// The same with the light's position moved to `light_point` (a sample on a spherical light);
/// directional lights ignore it.
LightIncidence light_incidence(const Light& light, Vec3 p, Vec3 light_point, MathMode math = MathMode::fast);

/// The light's ambient/diffuse/specular intensities.
const LightColor& light_color(const Light& light);
/// The radius of a spherical point or spot light (0: a point; directional lights have none).
float light_radius(const Light& light);
/// The position of a point or spot light (the origin for a directional light).
Vec3 light_position(const Light& light);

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
    MathMode math = MathMode::fast; ///< fast or exact pow (theory.md#fast-math)
};

/// Adds one light's per-light ambient term k_a L_a,k (outside attenuation and spot for the
/// lecture's equation, inside both for OpenGL's).
void add_light_ambient(ShadingTerms& t, const Material& m, const LightColor& c, const LightIncidence& inc,
                       LightingEquation eq);
/// Adds one light's diffuse and specular terms, scaled by `weight` (visibility in [0, 1], or
/// one sample's share of an area light). Only where n.l > 0. The specular lobe's pow per `math`.
void add_light_direct(ShadingTerms& t, const Material& m, const LightColor& c, const LightIncidence& inc, Vec3 n,
                      Vec3 v, float weight, MathMode math = MathMode::fast);

/// The local reflection model at a point: `p` world position, `n` unit shading normal facing
/// the viewer's side as the caller decides, `v` unit vector towards the viewer.
/// Specular is added only where n.l > 0, in both equations (theory.md#lighting-equations).
ShadingTerms shade_terms(const Material& m, Vec3 p, Vec3 n, Vec3 v, const LightingEnvironment& env);

/// The surface colour: `shade_terms(...).total()`.
inline Rgb surface_color(const Material& m, Vec3 p, Vec3 n, Vec3 v, const LightingEnvironment& env) {
    return shade_terms(m, p, n, v, env).total();
}

/// Adds the environment's light to the diffuse and specular terms at a point (unit `n` and `v`)
/// with the approximations of theory.md#environment-lighting: the prefiltered irradiance for the
/// diffuse term, prefiltered radiance about the mirror direction times the lobe's integral for
/// Phong and Blinn-Phong, and the split sum with a numerically integrated table for pbr.
void add_environment_light(ShadingTerms& t, const Material& m, const EnvironmentLighting& env, Vec3 n, Vec3 v);

} // namespace shade
