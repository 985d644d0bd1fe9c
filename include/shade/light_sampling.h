// Light sampling for the ray tracers (docs/theory.md#light-sampling, theory.md#unit-convention):
// for every light a direction from a shading point, the radiance arriving along it and the
// density of the choice. The lecture's lights are delta lights (point, spot, directional; the
// spherical lights of the ray tracer are not geometry either): their sample carries the whole
// estimate. Emissive triangles and spheres are area lights sampled by area or visible cap, with
// densities a BSDF-sampled hit can ask for (multiple importance sampling).
#pragma once

#include "shade/sampling.h"
#include "shade/shading.h"

namespace shade {

/// One light sample seen from a shading point.
struct LightSample {
    Vec3 wi;                   ///< unit, from the point towards the light
    float distance = INFINITY; ///< to the sampled point (infinite for directional and environment)
    Vec3 point;                ///< the sampled point on the light (finite lights)
    Vec3 normal;               ///< the light's surface normal there (area lights)
    Vec2 barycentric;          ///< where on an emissive triangle (for textured emission)
    /// Incident radiance along wi; for a delta light the whole estimate (then pdf = 1).
    Rgb radiance{0, 0, 0};
    float pdf = 0;      ///< solid-angle density (1 for delta lights)
    bool delta = false; ///< no BSDF sample can reach this light (no MIS)
};

/// The unit convention (theory.md#unit-convention): the radiance a lecture light's colour
/// stands for is pi x colour, so that f = kd / pi gives the lecture's kd colour max(n.l, 0).
inline constexpr float kLightUnitScale = kPi;

/// A point on a spherical light (centre `c`, radius `r`) seen from `p`, uniform in the solid
/// angle it subtends (PBR 4th ed., 6.2.4); uniform on its surface when p is inside.
Vec3 sample_sphere_light_point(Vec3 c, float r, Vec3 p, Vec2 u);

/// A sample of one of the lecture's lights at `p`, with `u` for spherical lights (radius > 0).
/// The radiance is pi x the diffuse colour x attenuation x spot factor; zero outside a spot's cone.
/// `math`: the fast or exact pow of the light's spot falloff (theory.md#fast-math).
LightSample sample_light(const Light& light, Vec3 p, Vec2 u, MathMode math);

/// An emitting triangle in world space.
struct EmissiveTriangle {
    Vec3 p0, p1, p2;
    Vec3 normal; ///< unit, the side the surface's normals face (which side emits is the caller's test)
    float area = 0;
};
/// A point on the triangle, uniform by area, as a sample from `p`; the caller fills in the
/// radiance (the material's emission there, on the side it leaves). pdf is converted to solid
/// angle, p_area d^2 / |cos theta_l|; 0 for a degenerate triangle.
LightSample sample_emissive_triangle(const EmissiveTriangle& t, Vec3 p, Vec2 u);
/// The solid-angle density of that sampling for the point `x` on the triangle seen from `p`.
float emissive_triangle_pdf(const EmissiveTriangle& t, Vec3 p, Vec3 x);

/// An emitting sphere of radius `radius` in its object space, placed by an affine transform.
struct EmissiveSphere {
    float radius = 0;
    Mat4 world_from_object, object_from_world, normal_from_object;
};
/// A point on the part of the sphere visible from `p` (the cap the tangent cone touches; the
/// whole sphere from inside), uniform by object-space area; pdf converted to world solid angle.
LightSample sample_emissive_sphere(const EmissiveSphere& s, Vec3 p, Vec2 u);
/// The solid-angle density of that sampling for the world point `x` on the sphere seen from `p`.
float emissive_sphere_pdf(const EmissiveSphere& s, Vec3 p, Vec3 x);
/// The sphere's world-space surface area (estimated for a non-uniform scale).
float emissive_sphere_area(const EmissiveSphere& s);

/// Whether emission leaves towards `w` (unit, away from the surface) from a surface whose
/// normal is `n`: the front side, or both for two-sided emission.
inline bool emits_towards(const Material& m, Vec3 n, Vec3 w) { return m.two_sided_emission || dot(n, w) > 0; }

} // namespace shade
