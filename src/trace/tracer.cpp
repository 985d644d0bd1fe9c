// The Whitted ray tracer (docs/raytracer.md): Embree BVH over world-space triangles, exact
// spheres as Embree user geometry, robust ray origins from floating-point error bounds, shadow
// rays (stratified over spherical lights), mirror reflection and Snell refraction weighted by
// the material's Fresnel mode, Beer-Lambert absorption inside dielectrics, environment light.
// Parallel over 16x16 tiles; every pixel sample seeds its own random numbers, so the picture is
// the same for any thread count.
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "sampling.h"
#include "shade/trace.h"

namespace shade {

namespace {

constexpr float kMachineEps = std::numeric_limits<float>::epsilon() * 0.5f;
constexpr float gamma_bound(int n) { return (n * kMachineEps) / (1 - n * kMachineEps); }
Vec3 abs(Vec3 v) { return {std::abs(v.x), std::abs(v.y), std::abs(v.z)}; }
Vec3 abs_transform(const Mat4& m, Vec3 v) {
    Vec3 r;
    for (int i = 0; i < 3; ++i)
        r[i] = std::abs(m.m[i][0]) * v.x + std::abs(m.m[i][1]) * v.y + std::abs(m.m[i][2]) * v.z;
    return r;
}
Rgb exp(Rgb a) { return {std::exp(a.x), std::exp(a.y), std::exp(a.z)}; }

// Branches whose path weight falls below this are not traced (docs/raytracer.md#recursion).
constexpr float kMinPathWeight = 1e-4f;
constexpr int kTile = 16;

} // namespace

struct TraceScene::Impl {
    struct MeshGeom {
        std::uint32_t object;
        std::vector<Vec3> position, normal; // world space; position padded for Embree
        std::vector<Vec4> tangent;          // world space, with the bitangent sign (meshes with uvs)
        const std::vector<std::uint32_t>* indices;
        const std::vector<Vec2>* uvs = nullptr; // the mesh's, or empty
        const Material* material = nullptr;
    };
    struct SphereGeom {
        std::uint32_t object;
        float radius;
        Mat4 world_from_object, object_from_world, normal_from_object;
    };
    enum class Kind : std::uint8_t { mesh, sphere };
    struct GeomRef {
        Kind kind;
        std::uint32_t index;
    };

    RTCDevice device = nullptr;
    RTCScene rtc = nullptr;
    std::vector<MeshGeom> meshes;
    std::vector<SphereGeom> spheres;
    std::vector<GeomRef> geoms; // by Embree geometry id

    explicit Impl(const Scene& scene) {
        device = rtcNewDevice(nullptr);
        if (!device) throw std::runtime_error("Embree: cannot create a device");
        rtc = rtcNewScene(device);
        rtcSetSceneFlags(rtc, RTC_SCENE_FLAG_ROBUST);
        // Embree keeps pointers to these elements (filter and sphere callbacks): no reallocation.
        meshes.reserve(scene.objects.size());
        spheres.reserve(scene.objects.size());
        for (std::uint32_t o = 0; o < scene.objects.size(); ++o) {
            const Object& obj = scene.objects[o];
            if (obj.sphere_radius > 0) {
                add_sphere(o, obj);
                continue;
            }
            const Mesh& m = scene.meshes[obj.mesh];
            if (m.indices.empty()) continue;
            MeshGeom g{o, {}, {}, {}, &m.indices, &m.uvs, &scene.materials[obj.material]};
            const Mat4 n_from_o = transpose(inverse(obj.world_from_object));
            g.position.reserve(m.positions.size() + 1);
            for (const Vec3& p : m.positions) g.position.push_back(transform_point(obj.world_from_object, p));
            for (const Vec3& n : m.normals) g.normal.push_back(normalize(transform_vector(n_from_o, n)));
            const float handedness = determinant(obj.world_from_object) < 0 ? -1.0f : 1.0f;
            for (const Vec4& t : m.tangents) {
                const Vec3 tw = normalize(transform_vector(obj.world_from_object, {t.x, t.y, t.z}));
                g.tangent.push_back({tw.x, tw.y, tw.z, t.w * handedness});
            }
            g.position.push_back({}); // Embree reads 16 bytes at the last vertex
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, g.position.data(), 0,
                                       sizeof(Vec3), m.positions.size());
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.indices.data(), 0,
                                       3 * sizeof(std::uint32_t), m.triangle_count());
            meshes.push_back(std::move(g));
            if (meshes.back().material->alpha_mask && !m.uvs.empty()) {
                // Alpha-masked surfaces: Embree asks the filter whether each hit counts.
                rtcSetGeometryUserData(geom, &meshes.back()); // meshes is reserved: the address stays
                rtcSetGeometryIntersectFilterFunction(geom, &alpha_filter);
                rtcSetGeometryOccludedFilterFunction(geom, &alpha_filter);
            }
            attach(geom, Kind::mesh, meshes.size() - 1);
        }
        rtcCommitScene(rtc);
    }
    ~Impl() {
        if (rtc) rtcReleaseScene(rtc);
        if (device) rtcReleaseDevice(device);
    }

    void add_sphere(std::uint32_t o, const Object& obj) {
        spheres.push_back({o, obj.sphere_radius, obj.world_from_object, inverse(obj.world_from_object),
                           transpose(inverse(obj.world_from_object))});
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
        rtcSetGeometryUserPrimitiveCount(geom, 1);
        rtcSetGeometryUserData(geom, &spheres.back());
        rtcSetGeometryBoundsFunction(geom, &sphere_bounds, nullptr);
        rtcSetGeometryIntersectFunction(geom, &sphere_intersect);
        rtcSetGeometryOccludedFunction(geom, &sphere_occluded);
        attach(geom, Kind::sphere, spheres.size() - 1);
    }

    // Commit `geom`, attach it to the scene and remember what its Embree id stands for.
    void attach(RTCGeometry geom, Kind kind, std::size_t index) {
        rtcCommitGeometry(geom);
        const unsigned id = rtcAttachGeometry(rtc, geom);
        rtcReleaseGeometry(geom);
        if (geoms.size() <= id) geoms.resize(id + 1);
        geoms[id] = {kind, static_cast<std::uint32_t>(index)};
    }

    // The nearest root of |o + t d|^2 = r^2 in object space, in (t_near, t_far), in double
    // precision; t is shared with the world ray since the transform is affine.
    static bool sphere_root(const SphereGeom& s, Vec3 o_world, Vec3 d_world, float t_near, float t_far, float& t) {
        const Vec3 o = transform_point(s.object_from_world, o_world);
        const Vec3 d = transform_vector(s.object_from_world, d_world);
        const double a = double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z;
        const double b = double(o.x) * d.x + double(o.y) * d.y + double(o.z) * d.z;
        const double c = double(o.x) * o.x + double(o.y) * o.y + double(o.z) * o.z - double(s.radius) * s.radius;
        const double disc = b * b - a * c;
        if (disc < 0) return false;
        const double sq = std::sqrt(disc);
        // Numerically stable roots (Press et al., "Numerical Recipes", 5.6).
        const double q = b < 0 ? -b + sq : -b - sq;
        double t0 = q / a, t1 = q != 0 ? c / q : t0;
        if (t0 > t1) std::swap(t0, t1);
        for (double cand : {t0, t1})
            if (cand > t_near && cand < t_far) {
                t = static_cast<float>(cand);
                return true;
            }
        return false;
    }

    // A hit on an alpha-masked mesh counts only where the material's alpha reaches its cut-off.
    static void alpha_filter(const RTCFilterFunctionNArguments* args) {
        if (args->N != 1 || !args->valid[0]) return;
        const auto& g = *static_cast<const MeshGeom*>(args->geometryUserPtr);
        const auto* hit = reinterpret_cast<const RTCHit*>(args->hit);
        const std::uint32_t* i = &(*g.indices)[3 * hit->primID];
        const auto& uv = *g.uvs;
        const Vec2 t = uv[i[0]] * (1 - hit->u - hit->v) + uv[i[1]] * hit->u + uv[i[2]] * hit->v;
        if (material_alpha(*g.material, t, 0) < g.material->alpha_cutoff) args->valid[0] = 0;
    }

    static void sphere_bounds(const RTCBoundsFunctionArguments* args) {
        const auto& s = *static_cast<const SphereGeom*>(args->geometryUserPtr);
        Bounds3 b;
        for (int i = 0; i < 8; ++i)
            b.extend(
                transform_point(s.world_from_object, {(i & 1) ? s.radius : -s.radius, (i & 2) ? s.radius : -s.radius,
                                                      (i & 4) ? s.radius : -s.radius}));
        *args->bounds_o = {b.lo.x, b.lo.y, b.lo.z, 0, b.hi.x, b.hi.y, b.hi.z, 0};
    }

    static void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
        if (args->N != 1 || !args->valid[0]) return;
        const auto& s = *static_cast<const SphereGeom*>(args->geometryUserPtr);
        auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
        float t;
        if (!sphere_root(s, {rh->ray.org_x, rh->ray.org_y, rh->ray.org_z},
                         {rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z}, rh->ray.tnear, rh->ray.tfar, t))
            return;
        rh->ray.tfar = t;
        rh->hit.u = rh->hit.v = 0;
        rh->hit.Ng_x = rh->hit.Ng_y = rh->hit.Ng_z = 0; // computed exactly in `intersect`
        rh->hit.primID = args->primID;
        rh->hit.geomID = args->geomID;
        rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }

    static void sphere_occluded(const RTCOccludedFunctionNArguments* args) {
        if (args->N != 1 || !args->valid[0]) return;
        const auto& s = *static_cast<const SphereGeom*>(args->geometryUserPtr);
        auto* r = reinterpret_cast<RTCRay*>(args->ray);
        float t;
        if (sphere_root(s, {r->org_x, r->org_y, r->org_z}, {r->dir_x, r->dir_y, r->dir_z}, r->tnear, r->tfar, t))
            r->tfar = -INFINITY; // Embree's "occluded" marker
    }
};

TraceScene::TraceScene(const Scene& scene) : m_impl(std::make_unique<Impl>(scene)) {}
TraceScene::~TraceScene() = default;

namespace {
// An Embree ray from ours, over (0, t_max).
RTCRay to_rtc(const Ray& ray, float t_max) {
    return {ray.origin.x,
            ray.origin.y,
            ray.origin.z,
            0.0f,
            ray.direction.x,
            ray.direction.y,
            ray.direction.z,
            0.0f,
            t_max,
            0xFFFFFFFFu,
            0,
            0};
}
} // namespace

std::optional<SurfaceHit> TraceScene::intersect(const Ray& ray, float t_max) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray = to_rtc(ray, t_max);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_impl->rtc, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    SurfaceHit h;
    h.t = rh.ray.tfar;
    h.primitive = rh.hit.primID;
    const Impl::GeomRef ref = m_impl->geoms[rh.hit.geomID];
    if (ref.kind == Impl::Kind::mesh) {
        const Impl::MeshGeom& g = m_impl->meshes[ref.index];
        h.object = g.object;
        const std::uint32_t* i = &(*g.indices)[3 * h.primitive];
        const float u = rh.hit.u, v = rh.hit.v, w = 1 - u - v;
        h.barycentric = {w, u, v};
        const Vec3 p0 = g.position[i[0]], p1 = g.position[i[1]], p2 = g.position[i[2]];
        // The hit from barycentrics, with its error bound (PBR 4th ed., 6.8.4).
        h.p = p0 * w + p1 * u + p2 * v;
        h.p_error = (abs(p0 * w) + abs(p1 * u) + abs(p2 * v)) * gamma_bound(7);
        h.ng = normalize(cross(p1 - p0, p2 - p0));
        h.n = normalize(g.normal[i[0]] * w + g.normal[i[1]] * u + g.normal[i[2]] * v);
        if (dot(h.n, h.n) == 0) h.n = h.ng;
        if (dot(h.ng, h.n) < 0) h.ng = -h.ng; // trust the mesh's normals over its winding
        // Hanika 2021, "Hacking the shadow terminator" (Ray Tracing Gems II, ch. 4): project p onto
        // the tangent plane of each vertex it lies below, and blend with the barycentrics. Done for
        // both sides, for rays leaving the front (vertex normals) or the back (their negation).
        const Vec3 vn[3] = {g.normal[i[0]], g.normal[i[1]], g.normal[i[2]]};
        const Vec3 vp[3] = {p0, p1, p2};
        h.p_smooth[0] = h.p_smooth[1] = h.p;
        for (int k = 0; k < 3; ++k) {
            const float d = dot(h.p - vp[k], vn[k]);
            h.p_smooth[0] -= vn[k] * (h.barycentric[k] * std::min(0.0f, d));
            h.p_smooth[1] -= vn[k] * (h.barycentric[k] * std::max(0.0f, d));
        }
        if (!g.uvs->empty()) {
            const Vec2 t0 = (*g.uvs)[i[0]], t1 = (*g.uvs)[i[1]], t2 = (*g.uvs)[i[2]];
            h.uv = t0 * w + t1 * u + t2 * v;
            const float uv_area = 0.5f * std::abs((t1.x - t0.x) * (t2.y - t0.y) - (t2.x - t0.x) * (t1.y - t0.y));
            const float area = 0.5f * length(cross(p1 - p0, p2 - p0));
            h.uv_per_area = area > 0 ? uv_area / area : 0;
            if (!g.tangent.empty()) {
                const Vec4 a = g.tangent[i[0]], b = g.tangent[i[1]], c = g.tangent[i[2]];
                h.frame = {normalize(Vec3{a.x, a.y, a.z} * w + Vec3{b.x, b.y, b.z} * u + Vec3{c.x, c.y, c.z} * v),
                           a.w < 0 ? -1.0f : 1.0f};
            } else {
                h.frame = triangle_tangent(p0, p1, p2, t0, t1, t2);
            }
        }
    } else {
        const Impl::SphereGeom& s = m_impl->spheres[ref.index];
        h.object = s.object;
        // Reproject the hit onto the exact sphere in object space (PBR 4th ed., 6.8.5).
        Vec3 po = transform_point(s.object_from_world, ray.origin + ray.direction * h.t);
        po = po * (s.radius / length(po));
        const Vec3 po_error = abs(po) * gamma_bound(5);
        h.p = transform_point(s.world_from_object, po);
        const Vec3 translation{s.world_from_object.m[0][3], s.world_from_object.m[1][3], s.world_from_object.m[2][3]};
        h.p_error = abs_transform(s.world_from_object, po_error) +
                    (abs_transform(s.world_from_object, abs(po)) + abs(translation)) * gamma_bound(3);
        h.ng = h.n = normalize(transform_vector(s.normal_from_object, po));
        h.barycentric = {1, 0, 0};
        h.p_smooth[0] = h.p_smooth[1] = h.p; // exact normals: no terminator problem
    }
    return h;
}

bool TraceScene::occluded(const Ray& ray, float t_max) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r = to_rtc(ray, t_max);
    rtcOccluded1(m_impl->rtc, &ctx, &r);
    return r.tfar < 0;
}

Vec3 offset_ray_origin(Vec3 p, Vec3 p_error, Vec3 ng, Vec3 w) {
    const Vec3 n = dot(w, ng) < 0 ? -ng : ng;
    // 1. Past the hit point's own error bound (PBR 4th ed., 6.8.6).
    Vec3 po = p + n * dot(abs(ng), p_error);
    // 2. Past the intersector's rounding: 256 ulps along the normal, or 2^-16 near the origin
    // where ulps vanish (Wachter & Binder 2019, "A fast and robust method for avoiding
    // self-intersection", Ray Tracing Gems ch. 6). Both scale with the floating-point numbers,
    // not with the scene.
    for (int i = 0; i < 3; ++i) {
        const auto of = static_cast<std::int32_t>(256.0f * n[i]);
        std::int32_t bits;
        std::memcpy(&bits, &po[i], sizeof bits);
        bits += po[i] < 0 ? -of : of;
        float moved;
        std::memcpy(&moved, &bits, sizeof moved);
        po[i] = std::abs(po[i]) < 1.0f / 32 ? po[i] + (1.0f / 65536) * n[i] : moved;
    }
    return po;
}

namespace {

class Integrator {
  public:
    Integrator(const Scene& scene, const TraceScene& accel, const RenderOptions& opt)
        : m_scene(scene), m_accel(accel), m_opt(opt) {
        // The world-space side of one sample's footprint: per unit distance for a pinhole, fixed
        // for an orthographic camera.
        const float per_sample =
            1 / (static_cast<float>(opt.height) * std::sqrt(static_cast<float>(std::max(opt.spp, 1))));
        m_ortho = scene.camera.type == Camera::Type::orthographic;
        m_spread = (m_ortho ? scene.camera.height : 2 * std::tan(scene.camera.fov / 2)) * per_sample;
    }

    float footprint(float distance) const { return m_ortho ? m_spread : m_spread * distance; }

    // Radiance arriving along `ray` (towards its origin), `depth` bounces after the primary hit.
    // `hit_geometry`, when given, tells whether the ray hit anything (the film's coverage).
    // `travelled` is the path's length before this ray (for texture mip levels).
    Rgb radiance(const Ray& ray, int depth, Rgb weight, detail::Rng& rng, std::uint64_t& rays,
                 bool* hit_geometry = nullptr, float travelled = 0) const {
        ++rays;
        const std::optional<SurfaceHit> hit = m_accel.intersect(ray);
        if (hit_geometry) *hit_geometry = hit.has_value();
        if (!hit) return environment_radiance(m_scene.environment, ray.direction);
        const Object& obj = m_scene.objects[hit->object];
        const Vec3 v = -ray.direction;
        // Shade the side the ray arrives on (two-sided); `front` tells whether it is the outside.
        const bool front = dot(hit->ng, v) >= 0;
        const Vec3 ng = front ? hit->ng : -hit->ng;
        Vec3 n = front ? hit->n : -hit->n;
        // Textures at the hit, with the mip level of the sample's footprint there.
        const Material& untextured = m_scene.materials[obj.material];
        Material with_textures;
        const bool textures = has_textures(untextured) && hit->uv_per_area > 0;
        if (textures) {
            const float side = footprint(travelled + hit->t);
            const float lod = texture_lod(untextured, hit->uv_per_area * side * side);
            with_textures = textured(untextured, hit->uv, lod);
            n = perturb_normal(untextured, hit->uv, lod, n, hit->frame);
        }
        const Material& m = textures ? with_textures : untextured;
        const float next_travelled = travelled + hit->t;

        Rgb result = local(*hit, m, n, ng, v, front, rng, rays).total();
        if (depth < m_opt.max_depth) {
            // Mirror and refraction directions need a normal facing the viewer: near silhouettes an
            // interpolated normal may not, and then the true one is used.
            const Vec3 nv = dot(n, v) > 0 ? n : ng;
            const float cos_i = std::max(dot(nv, v), 0.0f);
            const Rgb f = fresnel_reflectance(m, cos_i, front);
            const Rgb w_reflect = m.reflection * f;
            if (max_component(w_reflect * weight) > kMinPathWeight) {
                const Vec3 r = normalize(reflect(v, nv));
                const Ray next{offset_ray_origin(hit->p, hit->p_error, ng, r), r};
                result += w_reflect * radiance(next, depth + 1, weight * w_reflect, rng, rays, nullptr, next_travelled);
            }
            const bool conductor = m.fresnel == FresnelMode::conductor || m.fresnel == FresnelMode::conductor_approx;
            if (!conductor && max_component(m.transmission) > 0) {
                const float eta = front ? m.ior : 1 / m.ior;
                if (const std::optional<Vec3> t = refract(v, nv, eta)) {
                    const Rgb w_transmit =
                        m.fresnel == FresnelMode::none ? m.transmission : m.transmission * (Rgb{1, 1, 1} - f);
                    if (max_component(w_transmit * weight) > kMinPathWeight) {
                        const Ray next{offset_ray_origin(hit->p, hit->p_error, ng, *t), *t};
                        result += w_transmit *
                                  radiance(next, depth + 1, weight * w_transmit, rng, rays, nullptr, next_travelled);
                    }
                }
            }
        }
        // The ray travelled inside this object's medium: Beer-Lambert over its length.
        if (!front && max_component(m.absorption) > 0) result *= exp(m.absorption * -hit->t);
        return result;
    }

  private:
    const Scene& m_scene;
    const TraceScene& m_accel;
    const RenderOptions& m_opt;
    bool m_ortho = false;
    float m_spread = 0;

    // Shadow-ray origin: the hit lifted onto the smooth surface its vertex normals describe
    // (SurfaceHit::p_smooth), then offset past its error bound towards the lit side.
    static Vec3 shadow_origin(const SurfaceHit& h, Vec3 ng, Vec3 l, bool front) {
        const Vec3 p = h.p_smooth[front ? 0 : 1];
        return offset_ray_origin(p, h.p_error + abs(p - h.p) * gamma_bound(3), ng, dot(ng, l) >= 0 ? l : ng);
    }

  public:
    // The local model at a hit, with shadow rays: emission, ambient, diffuse, specular.
    ShadingTerms local(const SurfaceHit& h, const Material& m, Vec3 n, Vec3 ng, Vec3 v, bool front, detail::Rng& rng,
                       std::uint64_t& rays) const {
        ShadingTerms t{m.emission, m.ambient * m_scene.ambient, {}, {}};
        for (const Light& light : m_scene.lights) {
            const LightColor& c = light_color(light);
            const LightIncidence inc = light_incidence(light, h.p);
            add_light_ambient(t, m, c, inc, m_opt.lighting);
            const float radius = std::visit(
                [](const auto& l) {
                    if constexpr (requires { l.radius; })
                        return l.radius;
                    else
                        return 0.0f;
                },
                light);
            if (radius <= 0) {
                if (lambert(n, inc.l) <= 0 || inc.attenuation * inc.spot == 0) continue;
                ++rays;
                const bool blocked = m_accel.occluded({shadow_origin(h, ng, inc.l, front), inc.l}, inc.distance);
                if (!blocked) add_light_direct(t, m, c, inc, n, v, 1.0f);
                continue;
            }
            // A spherical light: stratified samples over the cone of directions it subtends.
            const Vec3 centre = std::visit(
                [](const auto& l) -> Vec3 {
                    if constexpr (requires { l.position; })
                        return l.position;
                    else
                        return {};
                },
                light);
            const int count = m_opt.light_samples;
            for (int s = 0; s < count; ++s) {
                const Vec2 u = detail::stratified(s, count, rng.uniform(), rng.uniform());
                const Vec3 x = sample_sphere(centre, radius, h.p, u);
                const LightIncidence li = light_incidence(light, h.p, x);
                if (lambert(n, li.l) <= 0 || li.attenuation * li.spot == 0) continue;
                ++rays;
                if (!m_accel.occluded({shadow_origin(h, ng, li.l, front), li.l}, li.distance))
                    add_light_direct(t, m, c, li, n, v, 1.0f / static_cast<float>(count));
            }
        }
        return t;
    }

  private:
    // A point on the sphere (centre c, radius r) seen from p, uniform in the solid angle it
    // subtends (PBR 4th ed., 6.2.4); uniform on its surface when p is inside.
    static Vec3 sample_sphere(Vec3 c, float r, Vec3 p, Vec2 u) {
        const Vec3 to_c = c - p;
        const float dc = length(to_c);
        if (dc <= r) {
            const float z = 1 - 2 * u.x, s = std::sqrt(std::max(0.0f, 1 - z * z)), phi = 2 * kPi * u.y;
            return c + Vec3{s * std::cos(phi), s * std::sin(phi), z} * r;
        }
        const float sin2_max = r * r / (dc * dc);
        const float cos_max = std::sqrt(std::max(0.0f, 1 - sin2_max));
        const float cos_t = 1 - u.x * (1 - cos_max);
        const float sin_t = std::sqrt(std::max(0.0f, 1 - cos_t * cos_t));
        const float phi = 2 * kPi * u.y;
        const Vec3 w = to_c / dc;
        Vec3 tx, ty;
        detail::basis(w, tx, ty);
        const Vec3 dir = tx * (sin_t * std::cos(phi)) + ty * (sin_t * std::sin(phi)) + w * cos_t;
        const float s = dc * cos_t - std::sqrt(std::max(0.0f, r * r - dc * dc * sin_t * sin_t));
        return p + dir * s;
    }
};

} // namespace

Film render_trace(const Scene& scene, const RenderOptions& opt, const ProgressFn& progress, TraceStats* stats) {
    const int width = opt.width, height = opt.height;
    Film film(width, height);
    film.alpha.assign(film.pixels.size(), 0.0f);
    const CameraMatrices cam =
        camera_matrices(scene.camera, static_cast<float>(width) / static_cast<float>(height), scene.bounds());
    std::atomic<std::uint64_t> total_rays{0};
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        const TraceScene accel(scene);
        const Integrator integrator(scene, accel, opt);
        const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
        std::atomic<int> done{0};
        std::mutex progress_mutex;
        tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
            std::uint64_t rays = 0;
            const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
            for (int y = y0; y < std::min(height, y0 + kTile); ++y)
                for (int x = x0; x < std::min(width, x0 + kTile); ++x) {
                    Rgb sum{0, 0, 0};
                    int covered = 0;
                    const std::uint64_t pixel = static_cast<std::uint64_t>(y) * width + x;
                    for (int s = 0; s < opt.spp; ++s) {
                        detail::Rng rng(pixel, static_cast<std::uint64_t>(s), opt.seed);
                        // One sample: the pixel centre. More: stratified jittered over the pixel (box filter).
                        const Vec2 u = opt.spp == 1 ? Vec2{0.5f, 0.5f}
                                                    : detail::stratified(s, opt.spp, rng.uniform(), rng.uniform());
                        const Ray ray = camera_ray(scene.camera, cam, static_cast<float>(x) + u.x,
                                                   static_cast<float>(y) + u.y, width, height);
                        bool hit = false;
                        sum += integrator.radiance(ray, 0, {1, 1, 1}, rng, rays, &hit);
                        covered += hit;
                    }
                    film.at(x, y) = sum / static_cast<float>(opt.spp);
                    film.alpha[pixel] = static_cast<float>(covered) / static_cast<float>(opt.spp);
                }
            total_rays += rays;
            const int d = ++done;
            if (progress) {
                std::unique_lock lock(progress_mutex, std::try_to_lock);
                if (lock.owns_lock()) progress(static_cast<float>(d) / static_cast<float>(tiles_x * tiles_y));
            }
        });
    });
    if (stats) stats->rays = total_rays;
    return film;
}

std::vector<AovImage> render_aovs(const Scene& scene, const RenderOptions& opt, std::span<const Aov> aovs) {
    const int width = opt.width, height = opt.height;
    const std::size_t nl = scene.lights.size();
    std::vector<AovImage> out;
    std::vector<int> first(std::size(kAovNames), -1); // index of each view's first image in `out`
    for (Aov a : aovs) {
        const auto k = static_cast<std::size_t>(a);
        if (first[k] >= 0) continue;
        first[k] = static_cast<int>(out.size());
        const bool per_light = a == Aov::ndotl || a == Aov::attenuation || a == Aov::spot;
        const bool radiance = a == Aov::diffuse || a == Aov::specular || a == Aov::ambient || a == Aov::emission;
        for (std::size_t l = 0; l < (per_light ? nl : 1); ++l) {
            AovImage img{std::string(kAovNames[k]) + (per_light ? ".light" + std::to_string(l) : ""),
                         Film(width, height), radiance};
            img.film.alpha.assign(img.film.pixels.size(), 0.0f);
            out.push_back(std::move(img));
        }
    }
    const CameraMatrices cam =
        camera_matrices(scene.camera, static_cast<float>(width) / static_cast<float>(height), scene.bounds());
    const bool shadowed = opt.renderer == Renderer::trace;
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        const TraceScene accel(scene);
        const Integrator integrator(scene, accel, opt);
        tbb::parallel_for(0, height, [&](int y) {
            std::uint64_t rays = 0;
            for (int x = 0; x < width; ++x) {
                const std::size_t pixel = static_cast<std::size_t>(y) * width + x;
                for (int s = 0; s < opt.spp; ++s) {
                    detail::Rng rng(pixel, static_cast<std::uint64_t>(s), opt.seed);
                    const Vec2 u =
                        opt.spp == 1 ? Vec2{0.5f, 0.5f} : detail::stratified(s, opt.spp, rng.uniform(), rng.uniform());
                    const Ray ray = camera_ray(scene.camera, cam, static_cast<float>(x) + u.x,
                                               static_cast<float>(y) + u.y, width, height);
                    const std::optional<SurfaceHit> hit = accel.intersect(ray);
                    if (!hit) continue;
                    const Material& m0 = scene.materials[scene.objects[hit->object].material];
                    Material with_textures;
                    const bool textures = has_textures(m0) && hit->uv_per_area > 0;
                    if (textures) with_textures = textured(m0, hit->uv, 0);
                    const Material& m = textures ? with_textures : m0;
                    const Vec3 v = -ray.direction;
                    const bool front = dot(hit->ng, v) >= 0;
                    const Vec3 ng = front ? hit->ng : -hit->ng, n = front ? hit->n : -hit->n;
                    const float w = 1.0f / static_cast<float>(opt.spp);
                    ShadingTerms terms{};
                    bool have_terms = false;
                    for (Aov a : aovs) {
                        const int base = first[static_cast<std::size_t>(a)];
                        auto add = [&](int i, Rgb c) {
                            out[i].film.pixels[pixel] += c * w;
                            out[i].film.alpha[pixel] += w;
                        };
                        if ((a == Aov::diffuse || a == Aov::specular || a == Aov::ambient || a == Aov::emission) &&
                            !have_terms) {
                            terms = shadowed
                                        ? integrator.local(*hit, m, n, ng, v, front, rng, rays)
                                        : shade_terms(m, hit->p, n, v, {scene.ambient, scene.lights, opt.lighting});
                            have_terms = true;
                        }
                        switch (a) {
                        case Aov::normal:
                            add(base, n);
                            break;
                        case Aov::depth: {
                            const float d = dot(hit->p - scene.camera.position, cam.forward);
                            add(base, {d, d, d});
                            break;
                        }
                        case Aov::fresnel:
                            add(base, fresnel_reflectance(m, std::max(dot(n, v), 0.0f), front));
                            break;
                        case Aov::diffuse:
                            add(base, terms.diffuse);
                            break;
                        case Aov::specular:
                            add(base, terms.specular);
                            break;
                        case Aov::ambient:
                            add(base, terms.ambient);
                            break;
                        case Aov::emission:
                            add(base, terms.emission);
                            break;
                        case Aov::ndotl:
                        case Aov::attenuation:
                        case Aov::spot:
                            for (std::size_t l = 0; l < nl; ++l) {
                                const LightIncidence inc = light_incidence(scene.lights[l], hit->p);
                                const float value = a == Aov::ndotl  ? lambert(n, inc.l)
                                                    : a == Aov::spot ? inc.spot
                                                                     : inc.attenuation;
                                add(base + static_cast<int>(l), {value, value, value});
                            }
                            break;
                        }
                    }
                }
            }
        });
    });
    return out;
}

} // namespace shade
