// The Whitted ray tracer (Whitted 1980, "An improved illumination model for shaded display"):
// the same scene, shading core and sensor as the rasterizer, plus shadow rays (hard, or soft from
// spherical lights), perfect mirror reflection, Snell refraction with total internal reflection,
// Fresnel weights, Beer-Lambert absorption and environment light. Embree finds the hits;
// built-in spheres are intersected exactly. docs/raytracer.md describes it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "shade/image.h"
#include "shade/options.h"
#include "shade/scene.h"

namespace shade {

/// What a trace did.
struct TraceStats {
    std::uint64_t rays = 0; ///< every ray cast: camera, reflection, refraction and shadow rays
};

/// A surface hit.
struct SurfaceHit {
    float t = 0;  ///< distance along the (unit) ray direction
    Vec3 p;       ///< world position
    Vec3 p_error; ///< conservative bound on the floating-point error of p, per axis
    Vec3 ng;      ///< unit geometric normal (counter-clockwise front for meshes, outward for spheres)
    Vec3 n;       ///< unit shading normal, on the same side as ng
    std::uint32_t object = 0;
    std::uint32_t primitive = 0;
    Vec3 barycentric;      ///< of p in the triangle (meshes)
    Vec2 uv;               ///< texture coordinates (meshes that have them)
    float uv_per_area = 0; ///< texture-space area per world area of the triangle (for mip levels)
    TangentFrame frame;    ///< for normal maps
    /// p lifted onto the smooth surface of the vertex normals, for rays leaving the front [0] and
    /// the back [1] (the shadow-terminator fix; equal to p for exact spheres)
    Vec3 p_smooth[2];
};

/// The acceleration structure over a scene's geometry (Embree BVH over world-space triangles,
/// exact spheres as user geometry). Build once, then query from any number of threads.
class TraceScene {
  public:
    /// `scene` must outlive this object and be valid.
    explicit TraceScene(const Scene& scene);
    ~TraceScene();
    TraceScene(const TraceScene&) = delete;
    TraceScene& operator=(const TraceScene&) = delete;

    /// The nearest hit along `ray` with distance in (0, t_max), if any.
    std::optional<SurfaceHit> intersect(const Ray& ray, float t_max = INFINITY) const;
    /// Whether anything lies along `ray` with distance in (0, t_max).
    bool occluded(const Ray& ray, float t_max) const;

    /// kPacket rays at once, those whose bit is set in `active` (bit k: rays[k]): Embree ray
    /// packets (16 lanes: on AVX-512 Embree's native width, elsewhere Embree splits them), faster
    /// than one at a time when the rays are coherent (a block of camera rays, the
    /// shadow rays of neighbouring points towards one light). The same answers as `intersect` and
    /// `occluded` ray by ray, up to float rounding; inactive lanes come back empty / unblocked.
    static constexpr int kPacket = 16;
    void intersect_packet(const Ray* rays, unsigned active, std::optional<SurfaceHit>* hits) const;
    void occluded_packet(const Ray* rays, const float* t_max, unsigned active, bool* blocked) const;
    /// A packet of rays in structure of arrays: lane k starts at (ox[k], oy[k], oz[k]), goes along
    /// the unit (dx[k], dy[k], dz[k]) and ends at t_max[k] (in (0, infinity]).
    struct RayLanes {
        alignas(64) float ox[kPacket], oy[kPacket], oz[kPacket];
        alignas(64) float dx[kPacket], dy[kPacket], dz[kPacket];
        alignas(64) float t_max[kPacket];
    };
    /// occluded_packet for rays already in lanes (the shadow rays of a batch of hits towards one
    /// light): the same answers, without a copy per ray. Inactive lanes may hold anything.
    void occluded_packet(const RayLanes& rays, unsigned active, bool* blocked) const;

    struct Impl;

  private:
    std::unique_ptr<Impl> m_impl;
};

/// A ray origin offset from a surface point just enough that the surface is not hit again: past
/// the point's floating-point error bound (Pharr, Jakob & Humphreys, "Physically Based
/// Rendering", 4th ed., 6.8.6), then 256 ulps further along the normal (Wachter & Binder 2019):
/// no per-scene epsilon. `w` is the direction the new ray leaves in; the offset goes to its side.
Vec3 offset_ray_origin(Vec3 p, Vec3 p_error, Vec3 ng, Vec3 w);

/// Render `scene` with the ray tracer (options.max_depth, options.spp, options.light_samples,
/// options.seed). With spp = 1 the camera ray goes through the pixel centre.
Film render_trace(const Scene& scene, const RenderOptions& options, const ProgressFn& progress = {},
                  TraceStats* stats = nullptr);
/// The same with an acceleration structure built before (over this `scene`), for frames that
/// reuse it (shade bench, the viewer): the frame time is then the tracing alone.
Film render_trace(const TraceScene& accel, const Scene& scene, const RenderOptions& options,
                  const ProgressFn& progress = {}, TraceStats* stats = nullptr);

/// Debug views of the local model ("arbitrary output variables", docs/cli.md#debug-views): the
/// terms at the first surface each camera ray hits.
enum class Aov {
    normal,      ///< unit shading normal (world), on the side facing the camera
    ndotl,       ///< max(n.l, 0), one image per light
    attenuation, ///< distance attenuation, one image per light
    spot,        ///< spot factor, one image per light
    fresnel,     ///< the material's Fresnel reflectance F(n.v) (1 for fresnel "none")
    diffuse,     ///< the diffuse term (shadowed with the ray tracer, unshadowed with the rasterizer)
    specular,    ///< the specular term (likewise)
    ambient,     ///< the ambient term (global and per light)
    emission,    ///< the emission term
    depth,       ///< distance along the camera's viewing axis
};
inline constexpr std::string_view kAovNames[] = {"normal",  "ndotl",    "attenuation", "spot",     "fresnel",
                                                 "diffuse", "specular", "ambient",     "emission", "depth"};

/// One debug view: the four terms (diffuse, specular, ambient, emission) are radiance, a `Film`
/// developed by the sensor like the picture; the others hold plain values, a `ValueImage`
/// (normal components in [-1, 1], depth in world units, ...), which the sensor does not take.
struct AovImage {
    std::string name;                     ///< "normal", "ndotl.light0", ...
    std::variant<Film, ValueImage> image; ///< coverage: the film's alpha, the values' coverage
    bool radiance() const { return std::holds_alternative<Film>(image); }
};

/// The channels of a value view: {"x", "y", "z"} (normal), {"r", "g", "b"} (fresnel), one named
/// after the view for the scalar ones (ndotl, attenuation, spot, depth).
std::vector<std::string> aov_channels(Aov a);

/// A value view as the display image to write or show: the values themselves, clamped to [0, 1]
/// (NaN as 0), the normal mapped from [-1, 1] to [0, 1], depth spread over [0, 1] between the
/// nearest and farthest covered pixel (`name` "normal", "depth"; any other name: clamped); a
/// one-channel image grey; uncovered pixels black, no alpha. Radiance views are films,
/// developed by the sensor like the picture.
DisplayImage aov_display_image(std::string_view name, const ValueImage& values);

/// Render the requested views with options.spp samples per pixel (the pixel centre for 1).
/// options.renderer decides whether the terms are shadowed (trace) or not (raster).
std::vector<AovImage> render_aovs(const Scene& scene, const RenderOptions& options, std::span<const Aov> aovs);

} // namespace shade
