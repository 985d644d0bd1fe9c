// What every ray tracer does at a hit, in one place: floating-point error bounds, the side the
// ray arrives on, the material with its textures at the mip level of the sample's footprint,
// and shadow-ray origins (internal to the trace module).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "shade/trace.h"

namespace shade::detail {

inline constexpr float kMachineEps = std::numeric_limits<float>::epsilon() * 0.5f;
/// PBR 4th ed., 6.8.1: the bound gamma_n on n rounded operations.
constexpr float gamma_bound(int n) { return (n * kMachineEps) / (1 - n * kMachineEps); }
inline Vec3 abs(Vec3 v) { return {std::abs(v.x), std::abs(v.y), std::abs(v.z)}; }
inline Rgb exp(Rgb a) { return {std::exp(a.x), std::exp(a.y), std::exp(a.z)}; }

/// The world-space side of one sample's footprint at a distance (for texture mip levels): per
/// unit distance for a pinhole, fixed for an orthographic camera.
class Footprint {
  public:
    Footprint(const Camera& c, int height, int spp) {
        const float per_sample = 1 / (static_cast<float>(height) * std::sqrt(static_cast<float>(std::max(spp, 1))));
        m_ortho = c.type == Camera::Type::orthographic;
        m_spread = (m_ortho ? c.height : 2 * std::tan(c.fov / 2)) * per_sample;
    }
    float side(float distance) const { return m_ortho ? m_spread : m_spread * distance; }

  private:
    bool m_ortho = false;
    float m_spread = 0;
};

/// A hit as the ray that found it sees it: the side, both normals turned to that side, the
/// shading normal with the normal map applied, and the material with its textures.
struct SurfacePoint {
    bool front = true; ///< the ray arrives on the side the surface's normal faces
    Vec3 ng, n, v;     ///< geometric and shading normals on the ray's side; v = -ray direction
    const Material* base = nullptr;
    /// the base with its textures looked up (in storage the caller keeps), when it has any
    const Material* with_textures = nullptr;
    const Material& material() const { return with_textures ? *with_textures : *base; }
};

/// The surface point of `hit` for a ray along `dir` without its textures: sides, normals, base
/// material. Then, where needs_textures(sp, hit) says so, add_textures.
inline void surface_point(const Scene& scene, const SurfaceHit& hit, Vec3 dir, SurfacePoint& sp) {
    sp.v = -dir;
    sp.front = dot(hit.ng, sp.v) >= 0;
    sp.ng = sp.front ? hit.ng : -hit.ng;
    sp.n = sp.front ? hit.n : -hit.n;
    sp.base = &scene.materials[scene.objects[hit.object].material];
    sp.with_textures = nullptr;
}
/// Whether the hit's material has textures to look up.
inline bool needs_textures(const SurfacePoint& sp, const SurfaceHit& hit) {
    return has_textures(*sp.base) && hit.uv_per_area > 0;
}
/// The textures of sp's material at the hit, into `storage` (which must outlive sp's use), and
/// the normal map; `footprint` is the world-space side of the sample's footprint at the hit (0:
/// the finest mip level).
inline void add_textures(const SurfaceHit& hit, float footprint, SurfacePoint& sp, std::optional<Material>& storage) {
    const float lod = texture_lod(*sp.base, hit.uv_per_area * footprint * footprint);
    storage = textured(*sp.base, hit.uv, lod);
    sp.with_textures = &*storage;
    sp.n = perturb_normal(*sp.base, hit.uv, lod, sp.n, hit.frame);
}
/// Both: the whole surface point, its textured material (if any) in `storage`.
inline void surface_point(const Scene& scene, const SurfaceHit& hit, Vec3 dir, float footprint, SurfacePoint& sp,
                          std::optional<Material>& storage) {
    surface_point(scene, hit, dir, sp);
    if (needs_textures(sp, hit)) add_textures(hit, footprint, sp, storage);
}

/// offset_ray_origin (shade/trace.h) with the side chosen: p moved along n, which is ng or -ng
/// (inline for the tracers' hits; the public function chooses n from the ray's direction).
inline Vec3 offset_along(Vec3 p, Vec3 p_error, Vec3 ng, Vec3 n) {
    // 1. Past the hit point's own error bound (PBR 4th ed., 6.8.6).
    Vec3 po = p + n * dot(abs(ng), p_error);
    // 2. Past the intersector's rounding: 256 ulps along the normal, or 2^-16 near the origin
    // where ulps vanish (Wachter & Binder 2019, "A fast and robust method for avoiding
    // self-intersection", Ray Tracing Gems ch. 6). Both scale with the floating-point numbers,
    // not with the scene.
    const auto move = [](float x, float ni) {
        const auto of = static_cast<std::int32_t>(256.0f * ni);
        const auto bits = std::bit_cast<std::int32_t>(x) + (x < 0 ? -of : of);
        return std::abs(x) < 1.0f / 32 ? x + (1.0f / 65536) * ni : std::bit_cast<float>(bits);
    };
    return {move(po.x, n.x), move(po.y, n.y), move(po.z, n.z)};
}
/// offset_ray_origin inline, for the tracers' mirror and refraction rays.
inline Vec3 offset_origin(Vec3 p, Vec3 p_error, Vec3 ng, Vec3 w) {
    return offset_along(p, p_error, ng, dot(w, ng) < 0 ? -ng : ng);
}

/// Shadow-ray origin: the hit lifted onto the smooth surface its vertex normals describe
/// (SurfaceHit::p_smooth), then offset past its error bound to the side `ng` faces (the side the
/// ray arrives on). It is the same point for every shadow ray leaving the hit: towards a light on
/// that side the offset goes that way, and towards one behind the surface it goes that way too (a
/// shadow ray through its own surface is blocked). One per hit serves all its lights.
inline Vec3 shadow_origin(const SurfaceHit& h, Vec3 ng, bool front) {
    const Vec3 p = h.p_smooth[front ? 0 : 1];
    // offset_ray_origin towards ng itself: the side is ng's (dot(ng, ng) is never negative)
    return offset_along(p, h.p_error + abs(p - h.p) * gamma_bound(3), ng, ng);
}
/// The same, for a shadow ray towards `l` (which does not move it).
inline Vec3 shadow_origin(const SurfaceHit& h, Vec3 ng, Vec3 l, bool front) {
    (void)l;
    return shadow_origin(h, ng, front);
}

/// Whether the emission of the surface at `sp` reaches the viewer (front side, or two-sided).
inline bool emission_visible(const SurfacePoint& sp) { return sp.front || sp.material().two_sided_emission; }

} // namespace shade::detail
