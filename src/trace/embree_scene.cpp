// The acceleration structure every ray tracer shares (docs/raytracer.md#geometry): an Embree BVH
// over world-space triangles, exact spheres as Embree user geometry intersected in double
// precision, alpha masks through Embree filters, hit points with floating-point error bounds and
// robust ray origins from them.
#include <bit>
#include <cstring>
#include <stdexcept>

#include <embree3/rtcore.h>

#include "math/lanes.h"
#include "shade/trace.h"
#include "surface.h"

namespace shade {

using detail::abs;
using detail::gamma_bound;

namespace {

// The nearest root of |o + t d|^2 = r^2 in object space, in (t_near, t_far), in double
// precision; t is shared with the world ray since the transform is affine. Written once over
// lanes: F and D are float and double for one ray, or four of each (the lanes of a packet, the
// same bits); the result is a mask in D's lanes, t the root where it is set.
using simd::f32x4;
using simd::f64x4;
[[gnu::always_inline]] inline double widen(float x) { return x; }
[[gnu::always_inline]] inline f64x4 widen(f32x4 x) { return __builtin_convertvector(x, f64x4); }
[[gnu::always_inline]] inline float narrow(double x) { return static_cast<float>(x); }
[[gnu::always_inline]] inline f32x4 narrow(f64x4 x) { return __builtin_convertvector(x, f32x4); }
// Lane-wise m ? a : b (for vectors GCC's ?: is lane-wise).
template <class M, class T> [[gnu::always_inline]] inline T pick(M m, T a, T b) { return m ? a : b; }

template <class F, class D>
[[gnu::always_inline]] inline auto sphere_root(const Mat4& mat, float radius, const F (&o_world)[3],
                                               const F (&d_world)[3], F t_near, F t_far, F& t) {
    const kernel::V3<F> o = kernel::transform_point(mat, kernel::V3<F>{o_world[0], o_world[1], o_world[2]});
    const kernel::V3<F> d = kernel::transform_vector(mat, kernel::V3<F>{d_world[0], d_world[1], d_world[2]});
    const D ox = widen(o.x), oy = widen(o.y), oz = widen(o.z);
    const D dx = widen(d.x), dy = widen(d.y), dz = widen(d.z);
    const D a = dx * dx + dy * dy + dz * dz;
    const D b = ox * dx + oy * dy + oz * dz;
    const D c = ox * ox + oy * oy + oz * oz - double(radius) * radius;
    const D disc = b * b - a * c;
    const auto real = (disc < 0.0) == 0; // NaN goes on, as in a scalar `if (disc < 0) return`
    const D sq = simd::sqrt_exact(pick(disc < 0.0, D{} + 0.0, disc));
    // Numerically stable roots (Press et al., "Numerical Recipes", 5.6).
    const D q = pick(b < 0.0, -b + sq, -b - sq);
    const D t0 = q / a, t1 = pick(q != 0.0, c / q, t0);
    const auto swap = t0 > t1;
    const D lo = pick(swap, t1, t0), hi = pick(swap, t0, t1);
    const D near = widen(t_near), far = widen(t_far);
    const auto in_lo = (lo > near) & (lo < far), in_hi = (hi > near) & (hi < far);
    t = narrow(pick(in_lo, lo, hi));
    return real & (in_lo | in_hi);
}

// The fields of an Embree ray packet's n lanes (RTCRayN) that the roots need.
struct RayFields {
    const float *o[3], *d[3], *t_near, *t_far;
};

// The roots of the lanes set in `lanes` of n (a multiple of 4, at most 16), four at a time
// (skipping fours with none set): bit k of the result set where lane k has one, t[k] then.
constexpr unsigned kMaxLanes = 16;
SHADE_SIMD_KERNEL unsigned sphere_root_lanes(const Mat4& m, float radius, const RayFields& ray, unsigned n,
                                             unsigned lanes, float* t) {
    unsigned found = 0;
    for (unsigned i = 0; i < n; i += 4) {
        if (!((lanes >> i) & 0xF)) continue;
        const auto get = [&](const float* field) {
            f32x4 v;
            std::memcpy(&v, field + i, sizeof v);
            return v;
        };
        const f32x4 o[3] = {get(ray.o[0]), get(ray.o[1]), get(ray.o[2])};
        const f32x4 d[3] = {get(ray.d[0]), get(ray.d[1]), get(ray.d[2])};
        f32x4 root;
        const auto hit = sphere_root<f32x4, f64x4>(m, radius, o, d, get(ray.t_near), get(ray.t_far), root);
        std::memcpy(t + i, &root, sizeof root);
        for (unsigned k = 0; k < 4; ++k) found |= hit[k] ? 1u << (i + k) : 0u;
    }
    return found & lanes;
}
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

    // A hit on an alpha-masked mesh counts only where the material's alpha reaches its cut-off.
    // Embree asks for one ray or for a packet's lanes (args->N), those where valid[i] is set.
    static void alpha_filter(const RTCFilterFunctionNArguments* args) {
        const auto& g = *static_cast<const MeshGeom*>(args->geometryUserPtr);
        for (unsigned k = 0; k < args->N; ++k) {
            if (!args->valid[k]) continue;
            const float hu = RTCHitN_u(args->hit, args->N, k), hv = RTCHitN_v(args->hit, args->N, k);
            const std::uint32_t* i = &(*g.indices)[3 * RTCHitN_primID(args->hit, args->N, k)];
            const auto& uv = *g.uvs;
            const Vec2 t = uv[i[0]] * (1 - hu - hv) + uv[i[1]] * hu + uv[i[2]] * hv;
            if (material_alpha(*g.material, t, 0) < g.material->alpha_cutoff) args->valid[k] = 0;
        }
    }

    // The lanes of `ray` (Embree's n lanes, those where valid[k] is set) that meet the sphere
    // in (tnear, tfar), as a bit mask, and their roots in t.
    static unsigned sphere_roots(const SphereGeom& s, RTCRayN* ray, unsigned n, const int* valid, float* t) {
        unsigned lanes = 0, found = 0;
        for (unsigned k = 0; k < n; ++k)
            if (valid[k]) lanes |= 1u << k;
        if (n % 4 == 0 && n <= kMaxLanes && std::popcount(lanes) > 1) {
            const RayFields f{{&RTCRayN_org_x(ray, n, 0), &RTCRayN_org_y(ray, n, 0), &RTCRayN_org_z(ray, n, 0)},
                              {&RTCRayN_dir_x(ray, n, 0), &RTCRayN_dir_y(ray, n, 0), &RTCRayN_dir_z(ray, n, 0)},
                              &RTCRayN_tnear(ray, n, 0),
                              &RTCRayN_tfar(ray, n, 0)};
            found = sphere_root_lanes(s.object_from_world, s.radius, f, n, lanes, t);
        } else {
            for (unsigned m = lanes; m; m &= m - 1) {
                const auto k = static_cast<unsigned>(std::countr_zero(m));
                const float o[3] = {RTCRayN_org_x(ray, n, k), RTCRayN_org_y(ray, n, k), RTCRayN_org_z(ray, n, k)};
                const float d[3] = {RTCRayN_dir_x(ray, n, k), RTCRayN_dir_y(ray, n, k), RTCRayN_dir_z(ray, n, k)};
                if (sphere_root<float, double>(s.object_from_world, s.radius, o, d, RTCRayN_tnear(ray, n, k),
                                               RTCRayN_tfar(ray, n, k), t[k]))
                    found |= 1u << k;
            }
        }
        return found;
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

    // Intersect and occluded callbacks: one ray, or the valid lanes of a packet (args->N), whose
    // roots sphere_roots finds four at a time.
    static void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
        const auto& s = *static_cast<const SphereGeom*>(args->geometryUserPtr);
        const unsigned n = args->N;
        RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, n);
        RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, n);
        alignas(32) float t[kMaxLanes];
        const unsigned found = sphere_roots(s, ray, n, args->valid, t);
        for (unsigned m = found; m; m &= m - 1) {
            const auto k = static_cast<unsigned>(std::countr_zero(m));
            RTCRayN_tfar(ray, n, k) = t[k];
            RTCHitN_u(hit, n, k) = RTCHitN_v(hit, n, k) = 0;
            // The normal is computed exactly in `hit_from`.
            RTCHitN_Ng_x(hit, n, k) = RTCHitN_Ng_y(hit, n, k) = RTCHitN_Ng_z(hit, n, k) = 0;
            RTCHitN_primID(hit, n, k) = args->primID;
            RTCHitN_geomID(hit, n, k) = args->geomID;
            RTCHitN_instID(hit, n, k, 0) = RTC_INVALID_GEOMETRY_ID;
        }
    }

    static void sphere_occluded(const RTCOccludedFunctionNArguments* args) {
        const auto& s = *static_cast<const SphereGeom*>(args->geometryUserPtr);
        const unsigned n = args->N;
        alignas(32) float t[kMaxLanes];
        const unsigned found = sphere_roots(s, args->ray, n, args->valid, t);
        for (unsigned m = found; m; m &= m - 1)
            RTCRayN_tfar(args->ray, n, std::countr_zero(m)) = -INFINITY; // Embree's "occluded" marker
    }

    // The hit Embree found along `ray` (distance t, geometry, primitive, barycentrics u, v),
    // written into `h` (value-initialised).
    void hit_from(const Ray& ray, float t, unsigned geom_id, unsigned prim_id, float u, float v, SurfaceHit& h) const;
    // The hits of a packet's valid lanes, as hit_from gives them lane by lane (the same bits).
    void packet_hits(const Ray* rays, const RTCRayHit16& rh, const int* valid, std::optional<SurfaceHit>* hits) const;
    // hit_from's parts: a mesh hit's texture coordinates and tangent frame (meshes with uvs,
    // after the barycentrics), and the whole hit on an exact sphere (after t).
    static void mesh_uv(const MeshGeom& g, SurfaceHit& h);
    static void sphere_hit(const SphereGeom& s, const Ray& ray, SurfaceHit& h);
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

namespace {
using kernel::V3;

// The lane helpers the triangle hit needs, for one lane (float) or eight (simd::f32x8).
[[gnu::always_inline]] inline float magnitude(float x) { return std::abs(x); }
[[gnu::always_inline]] inline simd::f32x8 magnitude(simd::f32x8 x) {
    return fast::from_bits(fast::bits(x) & 0x7fffffff); // std::abs: the sign bit cleared
}
template <class F> [[gnu::always_inline]] inline V3<F> magnitude(V3<F> a) {
    return {magnitude(a.x), magnitude(a.y), magnitude(a.z)};
}

// What a hit on a triangle gives, for one lane or eight.
template <class F> struct TriangleHit { V3<F> p, p_error, ng, n, p_smooth[2]; };

// The hit at barycentrics (1 - u - v, u, v) of the triangle with vertices `vp` and vertex normals
// `vn`: written once for the single-ray hit_from (F = float) and the packets' (F = f32x8), so
// both give the same bits.
template <class F>
[[gnu::always_inline]] inline TriangleHit<F> triangle_hit(const V3<F> (&vp)[3], const V3<F> (&vn)[3], F u, F v) {
    TriangleHit<F> h;
    const F w = 1.0f - u - v;
    const F b[3] = {w, u, v};
    // The hit from barycentrics, with its error bound (PBR 4th ed., 6.8.4).
    h.p = vp[0] * w + vp[1] * u + vp[2] * v;
    h.p_error = (magnitude(vp[0] * w) + magnitude(vp[1] * u) + magnitude(vp[2] * v)) * (F{} + gamma_bound(7));
    h.ng = kernel::normalize(kernel::cross(vp[1] - vp[0], vp[2] - vp[0]));
    const V3<F> n = kernel::normalize(vn[0] * w + vn[1] * u + vn[2] * v);
    h.n = kernel::select3(kernel::dot(n, n) == 0.0f, h.ng, n);
    h.ng = kernel::select3(kernel::dot(h.ng, h.n) < 0.0f, -h.ng, h.ng); // trust the mesh's normals over its winding
    // Hanika 2021, "Hacking the shadow terminator" (Ray Tracing Gems II, ch. 4): project p onto
    // the tangent plane of each vertex it lies below, and blend with the barycentrics. Done for
    // both sides, for rays leaving the front (vertex normals) or the back (their negation).
    h.p_smooth[0] = h.p_smooth[1] = h.p;
    for (int k = 0; k < 3; ++k) {
        const F d = kernel::dot(h.p - vp[k], vn[k]);
        h.p_smooth[0] = h.p_smooth[0] - vn[k] * (b[k] * fast::select(d < 0.0f, d, F{})); // std::min(0, d)
        h.p_smooth[1] = h.p_smooth[1] - vn[k] * (b[k] * fast::select(0.0f < d, d, F{})); // std::max(0, d)
    }
    return h;
}

constexpr int kPacket = TraceScene::kPacket;
static_assert(kPacket % simd::kLanes == 0);
// A packet's triangle hits in structure of arrays: [vertex][axis][lane] in, [axis][lane] out.
struct TriangleLanes {
    alignas(32) float p[3][3][kPacket], n[3][3][kPacket], u[kPacket], v[kPacket];
};
struct TriangleHitLanes {
    alignas(32) float p[3][kPacket], p_error[3][kPacket], ng[3][kPacket], n[3][kPacket], p_smooth[2][3][kPacket];
};

// Eight lanes, from i, of a structure-of-arrays 3-vector (always inlined: they take and give
// eight-lane vectors, which a kernel's AVX2 clone and baseline code pass differently).
[[gnu::always_inline]] inline V3<simd::f32x8> load3(const float (&a)[3][kPacket], int i) {
    return {simd::load(a[0] + i), simd::load(a[1] + i), simd::load(a[2] + i)};
}
[[gnu::always_inline]] inline void store3(float (&a)[3][kPacket], int i, const V3<simd::f32x8>& x) {
    simd::store(a[0] + i, x.x);
    simd::store(a[1] + i, x.y);
    simd::store(a[2] + i, x.z);
}

SHADE_SIMD_KERNEL void triangle_hit_lanes(const TriangleLanes& in, TriangleHitLanes& out) {
    using F = simd::f32x8;
    for (int i = 0; i < kPacket; i += simd::kLanes) {
        const V3<F> vp[3] = {load3(in.p[0], i), load3(in.p[1], i), load3(in.p[2], i)};
        const V3<F> vn[3] = {load3(in.n[0], i), load3(in.n[1], i), load3(in.n[2], i)};
        const TriangleHit<F> h = triangle_hit(vp, vn, simd::load(in.u + i), simd::load(in.v + i));
        store3(out.p, i, h.p);
        store3(out.p_error, i, h.p_error);
        store3(out.ng, i, h.ng);
        store3(out.n, i, h.n);
        store3(out.p_smooth[0], i, h.p_smooth[0]);
        store3(out.p_smooth[1], i, h.p_smooth[1]);
    }
}

// abs_transform, for one lane or eight (transform_point and transform_vector: math/lanes.h).
template <class F> [[gnu::always_inline]] inline V3<F> abs_to(const Mat4& a, V3<F> v) {
    const auto& m = a.m;
    V3<F> r;
    F* c[3] = {&r.x, &r.y, &r.z};
    for (int i = 0; i < 3; ++i) *c[i] = std::abs(m[i][0]) * v.x + std::abs(m[i][1]) * v.y + std::abs(m[i][2]) * v.z;
    return r;
}

// What a hit on an exact sphere gives, for one lane or eight.
template <class F> struct SphereHit { V3<F> p, p_error, n; };
// The hit at distance t along o + t d (world space) reprojected onto the exact sphere in object
// space (PBR 4th ed., 6.8.5), with its error bound and normal: written once for the single ray
// and the packets' lanes.
template <class F>
[[gnu::always_inline]] inline SphereHit<F> sphere_hit_at(const Mat4& object_from_world, const Mat4& world_from_object,
                                                         const Mat4& normal_from_object, float radius, V3<F> o, V3<F> d,
                                                         F t) {
    V3<F> po = kernel::transform_point(object_from_world, o + d * t);
    po = po * (radius / simd::sqrt_exact(kernel::dot(po, po)));
    const V3<F> po_error = magnitude(po) * (F{} + gamma_bound(5));
    SphereHit<F> h;
    h.p = kernel::transform_point(world_from_object, po);
    const auto& w = world_from_object.m;
    const V3<F> translation = kernel::splat3<F>({std::abs(w[0][3]), std::abs(w[1][3]), std::abs(w[2][3])});
    h.p_error = abs_to(world_from_object, po_error) +
                (abs_to(world_from_object, magnitude(po)) + translation) * (F{} + gamma_bound(3));
    h.n = kernel::normalize(kernel::transform_vector(normal_from_object, po));
    return h;
}

// A packet's lanes on one sphere in structure of arrays: rays and distances in, hits out.
struct SphereLanes {
    alignas(32) float o[3][kPacket], d[3][kPacket], t[kPacket];
    alignas(32) float p[3][kPacket], p_error[3][kPacket], n[3][kPacket];
};
SHADE_SIMD_KERNEL void sphere_hit_lanes(const Mat4& object_from_world, const Mat4& world_from_object,
                                        const Mat4& normal_from_object, float radius, unsigned lanes, SphereLanes& s) {
    using F = simd::f32x8;
    for (int i = 0; i < kPacket; i += simd::kLanes) {
        if (!((lanes >> i) & ((1u << simd::kLanes) - 1))) continue;
        const SphereHit<F> h = sphere_hit_at(object_from_world, world_from_object, normal_from_object, radius,
                                             load3(s.o, i), load3(s.d, i), simd::load(s.t + i));
        store3(s.p, i, h.p);
        store3(s.p_error, i, h.p_error);
        store3(s.n, i, h.n);
    }
}

V3<float> v3(Vec3 a) { return {a.x, a.y, a.z}; }
Vec3 vec3(V3<float> a) { return {a.x, a.y, a.z}; }
} // namespace

void TraceScene::Impl::mesh_uv(const MeshGeom& g, SurfaceHit& h) {
    const std::uint32_t* i = &(*g.indices)[3 * h.primitive];
    const float w = h.barycentric.x, u = h.barycentric.y, v = h.barycentric.z;
    const Vec3 p0 = g.position[i[0]], p1 = g.position[i[1]], p2 = g.position[i[2]];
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

void TraceScene::Impl::hit_from(const Ray& ray, float t, unsigned geom_id, unsigned prim_id, float u, float v,
                                SurfaceHit& h) const {
    h.t = t;
    h.primitive = prim_id;
    const GeomRef ref = geoms[geom_id];
    if (ref.kind == Kind::mesh) {
        const MeshGeom& g = meshes[ref.index];
        h.object = g.object;
        const std::uint32_t* i = &(*g.indices)[3 * h.primitive];
        const V3<float> vp[3] = {v3(g.position[i[0]]), v3(g.position[i[1]]), v3(g.position[i[2]])};
        const V3<float> vn[3] = {v3(g.normal[i[0]]), v3(g.normal[i[1]]), v3(g.normal[i[2]])};
        const TriangleHit<float> th = triangle_hit(vp, vn, u, v);
        h.barycentric = {1 - u - v, u, v};
        h.p = vec3(th.p);
        h.p_error = vec3(th.p_error);
        h.ng = vec3(th.ng);
        h.n = vec3(th.n);
        h.p_smooth[0] = vec3(th.p_smooth[0]);
        h.p_smooth[1] = vec3(th.p_smooth[1]);
        if (!g.uvs->empty()) mesh_uv(g, h);
    } else {
        sphere_hit(spheres[ref.index], ray, h);
    }
}

void TraceScene::Impl::sphere_hit(const SphereGeom& s, const Ray& ray, SurfaceHit& h) {
    h.object = s.object;
    const SphereHit<float> sh = sphere_hit_at(s.object_from_world, s.world_from_object, s.normal_from_object, s.radius,
                                              v3(ray.origin), v3(ray.direction), h.t);
    h.p = vec3(sh.p);
    h.p_error = vec3(sh.p_error);
    h.ng = h.n = vec3(sh.n);
    h.barycentric = {1, 0, 0};
    h.p_smooth[0] = h.p_smooth[1] = h.p; // exact normals: no terminator problem
}

void TraceScene::Impl::packet_hits(const Ray* rays, const RTCRayHit16& rh, const int* valid,
                                   std::optional<SurfaceHit>* hits) const {
    // The lanes on meshes: their triangles' indices loaded for all lanes, then their vertices
    // (many loads in flight at once), then every hit's point, error bound, normals and
    // shadow-terminator points eight lanes at a time; then each hit written in one piece (the
    // lanes on spheres built one by one).
    TriangleLanes in{};
    const MeshGeom* mesh[kPacket];
    const std::uint32_t* index[kPacket];
    unsigned hit_lanes = 0, on_mesh = 0;
    for (int k = 0; k < kPacket; ++k) {
        const unsigned geom_id = rh.hit.geomID[k];
        if (!valid[k] || geom_id == RTC_INVALID_GEOMETRY_ID) continue;
        hit_lanes |= 1u << k;
        const GeomRef ref = geoms[geom_id];
        if (ref.kind != Kind::mesh) continue;
        on_mesh |= 1u << k;
        mesh[k] = &meshes[ref.index];
        index[k] = &(*mesh[k]->indices)[3 * rh.hit.primID[k]];
    }
    std::uint32_t vertex[3][kPacket];
    for (unsigned m = on_mesh; m; m &= m - 1) {
        const auto k = static_cast<unsigned>(std::countr_zero(m));
        for (int j = 0; j < 3; ++j) vertex[j][k] = index[k][j];
    }
    for (unsigned m = on_mesh; m; m &= m - 1) {
        const auto k = static_cast<unsigned>(std::countr_zero(m));
        in.u[k] = rh.hit.u[k];
        in.v[k] = rh.hit.v[k];
        for (int j = 0; j < 3; ++j) {
            const Vec3 p = mesh[k]->position[vertex[j][k]], n = mesh[k]->normal[vertex[j][k]];
            in.p[j][0][k] = p.x, in.p[j][1][k] = p.y, in.p[j][2][k] = p.z;
            in.n[j][0][k] = n.x, in.n[j][1][k] = n.y, in.n[j][2][k] = n.z;
        }
    }
    TriangleHitLanes out;
    if (on_mesh) triangle_hit_lanes(in, out);
    // The lanes on spheres, sphere by sphere, eight lanes at a time; their hits into `on`.
    SphereLanes sphere_in{}, on;
    for (unsigned todo = hit_lanes & ~on_mesh; todo;) {
        const auto k0 = static_cast<unsigned>(std::countr_zero(todo));
        const std::uint32_t sphere = geoms[rh.hit.geomID[k0]].index;
        unsigned group = 0;
        for (unsigned m = todo; m; m &= m - 1) {
            const auto k = static_cast<unsigned>(std::countr_zero(m));
            if (geoms[rh.hit.geomID[k]].index != sphere) continue;
            group |= 1u << k;
            const Ray& r = rays[k];
            for (int a = 0; a < 3; ++a) sphere_in.o[a][k] = r.origin[a], sphere_in.d[a][k] = r.direction[a];
            sphere_in.t[k] = rh.ray.tfar[k];
        }
        todo &= ~group;
        const SphereGeom& g = spheres[sphere];
        sphere_hit_lanes(g.object_from_world, g.world_from_object, g.normal_from_object, g.radius, group, sphere_in);
        for (unsigned m = group; m; m &= m - 1) {
            const auto k = static_cast<unsigned>(std::countr_zero(m));
            for (int a = 0; a < 3; ++a) {
                on.p[a][k] = sphere_in.p[a][k];
                on.p_error[a][k] = sphere_in.p_error[a][k];
                on.n[a][k] = sphere_in.n[a][k];
            }
        }
    }
    const auto get = [](const float(&a)[3][kPacket], int k) { return Vec3{a[0][k], a[1][k], a[2][k]}; };
    for (int k = 0; k < kPacket; ++k) {
        if (!((hit_lanes >> k) & 1)) {
            hits[k].reset();
            continue;
        }
        if ((on_mesh >> k) & 1) {
            // Every field given (no zeroing first), the texture ones their defaults until mesh_uv.
            const float u = rh.hit.u[k], v = rh.hit.v[k];
            SurfaceHit& h = hits[k].emplace(SurfaceHit{rh.ray.tfar[k],
                                                       get(out.p, k),
                                                       get(out.p_error, k),
                                                       get(out.ng, k),
                                                       get(out.n, k),
                                                       mesh[k]->object,
                                                       rh.hit.primID[k],
                                                       {1 - u - v, u, v},
                                                       {},
                                                       0,
                                                       {},
                                                       {get(out.p_smooth[0], k), get(out.p_smooth[1], k)}});
            if (!mesh[k]->uvs->empty()) mesh_uv(*mesh[k], h);
        } else {
            const Vec3 p = get(on.p, k), n = get(on.n, k);
            hits[k].emplace(SurfaceHit{rh.ray.tfar[k],
                                       p,
                                       get(on.p_error, k),
                                       n,
                                       n,
                                       spheres[geoms[rh.hit.geomID[k]].index].object,
                                       rh.hit.primID[k],
                                       {1, 0, 0},
                                       {},
                                       0,
                                       {},
                                       {p, p}}); // exact normals: no terminator problem
        }
    }
}

std::optional<SurfaceHit> TraceScene::intersect(const Ray& ray, float t_max) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray = to_rtc(ray, t_max);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_impl->rtc, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    std::optional<SurfaceHit> h(std::in_place);
    m_impl->hit_from(ray, rh.ray.tfar, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v, *h);
    return h;
}

bool TraceScene::occluded(const Ray& ray, float t_max) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r = to_rtc(ray, t_max);
    rtcOccluded1(m_impl->rtc, &ctx, &r);
    return r.tfar < 0;
}

namespace {
// Lanes with fewer rays than this go one at a time: a packet's traversal pays only when it shares
// nodes among several rays.
constexpr int kMinPacketLanes = 3;

// The valid mask of a packet's `active` lanes, and the fields every lane sets alike.
template <class RTCRayPacket> void packet_constants(unsigned active, RTCRayPacket& r, int* valid) {
    for (int k = 0; k < TraceScene::kPacket; ++k) {
        valid[k] = (active >> k) & 1 ? -1 : 0;
        r.tnear[k] = 0;
        r.time[k] = 0;
        r.mask[k] = 0xFFFFFFFFu;
        r.id[k] = 0;
        r.flags[k] = 0;
    }
}

// The lanes of an Embree packet from ours (inactive lanes: valid 0).
template <class RTCRayPacket>
void to_rtc_packet(const Ray* rays, const float* t_max, unsigned active, RTCRayPacket& r, int* valid) {
    packet_constants(active, r, valid);
    for (int k = 0; k < TraceScene::kPacket; ++k) {
        const Ray& ray = rays[valid[k] ? k : std::countr_zero(active)]; // inactive lanes: a copy of an active one
        r.org_x[k] = ray.origin.x;
        r.org_y[k] = ray.origin.y;
        r.org_z[k] = ray.origin.z;
        r.dir_x[k] = ray.direction.x;
        r.dir_y[k] = ray.direction.y;
        r.dir_z[k] = ray.direction.z;
        r.tfar[k] = t_max ? t_max[k] : INFINITY;
    }
}

// An intersection context for packets of coherent rays (INCOHERENT makes Embree trace the lanes
// one by one: docs/performance.md).
RTCIntersectContext coherent_context() {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    return ctx;
}

// The shadow packet `r` (its `valid` lanes) traced: blocked[k] where lane k meets an occluder.
void occluded16(RTCScene scene, RTCRay16& r, const int* valid, bool* blocked) {
    RTCIntersectContext ctx = coherent_context();
    rtcOccluded16(valid, scene, &ctx, &r);
    for (int k = 0; k < TraceScene::kPacket; ++k) blocked[k] = valid[k] && r.tfar[k] < 0;
}
} // namespace

void TraceScene::intersect_packet(const Ray* rays, unsigned active, std::optional<SurfaceHit>* hits) const {
    if (std::popcount(active) < kMinPacketLanes) {
        for (int k = 0; k < kPacket; ++k) hits[k] = (active >> k) & 1 ? intersect(rays[k]) : std::nullopt;
        return;
    }
    RTCIntersectContext ctx = coherent_context();
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kPacket];
    to_rtc_packet(rays, nullptr, active, rh.ray, valid);
    for (int k = 0; k < kPacket; ++k) rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect16(valid, m_impl->rtc, &ctx, &rh);
    m_impl->packet_hits(rays, rh, valid, hits);
}

void TraceScene::occluded_packet(const Ray* rays, const float* t_max, unsigned active, bool* blocked) const {
    if (std::popcount(active) < kMinPacketLanes) {
        for (int k = 0; k < kPacket; ++k) blocked[k] = (active >> k) & 1 && occluded(rays[k], t_max[k]);
        return;
    }
    alignas(64) RTCRay16 r;
    alignas(64) int valid[kPacket];
    to_rtc_packet(rays, t_max, active, r, valid);
    occluded16(m_impl->rtc, r, valid, blocked);
}

void TraceScene::occluded_packet(const RayLanes& rays, unsigned active, bool* blocked) const {
    const auto ray = [&](int k) {
        return Ray{{rays.ox[k], rays.oy[k], rays.oz[k]}, {rays.dx[k], rays.dy[k], rays.dz[k]}};
    };
    if (std::popcount(active) < kMinPacketLanes) {
        for (int k = 0; k < kPacket; ++k) blocked[k] = (active >> k) & 1 && occluded(ray(k), rays.t_max[k]);
        return;
    }
    alignas(64) RTCRay16 r;
    alignas(64) int valid[kPacket];
    constexpr std::size_t lanes = sizeof(float) * kPacket;
    std::memcpy(r.org_x, rays.ox, lanes);
    std::memcpy(r.org_y, rays.oy, lanes);
    std::memcpy(r.org_z, rays.oz, lanes);
    std::memcpy(r.dir_x, rays.dx, lanes);
    std::memcpy(r.dir_y, rays.dy, lanes);
    std::memcpy(r.dir_z, rays.dz, lanes);
    std::memcpy(r.tfar, rays.t_max, lanes);
    packet_constants(active, r, valid);
    const auto first = static_cast<unsigned>(std::countr_zero(active));
    for (int k = 0; k < kPacket; ++k) {
        if (!valid[k]) { // inactive lanes: a copy of an active one (whatever the caller left there)
            r.org_x[k] = rays.ox[first], r.org_y[k] = rays.oy[first], r.org_z[k] = rays.oz[first];
            r.dir_x[k] = rays.dx[first], r.dir_y[k] = rays.dy[first], r.dir_z[k] = rays.dz[first];
            r.tfar[k] = rays.t_max[first];
        }
    }
    occluded16(m_impl->rtc, r, valid, blocked);
}

Vec3 offset_ray_origin(Vec3 p, Vec3 p_error, Vec3 ng, Vec3 w) { return detail::offset_origin(p, p_error, ng, w); }

} // namespace shade
