// The Whitted ray tracer (whitted.h, docs/raytracer.md): recursion over mirror and refraction
// rays, shadow rays towards every light (stratified over spherical lights), parallel over 16x16
// tiles. Every pixel sample seeds its own random numbers, so the picture is the same for any
// thread count.
#include "whitted.h"

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <span>
#include <type_traits>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "scene/camera_lanes.h"
#include "shade/light_sampling.h"
#include "shading/batch_shading.h"

namespace shade {

namespace detail {

namespace {
// Branches whose path weight falls below this are not traced (docs/raytracer.md#recursion).
constexpr float kMinPathWeight = 1e-4f;
constexpr int kTile = 16;
// Mirror and refraction rays go on as a batch while at least this many lanes follow, up to this
// depth; past either, one ray at a time.
constexpr int kMinBatchLanes = 2;
constexpr int kMaxBatchDepth = 4;

// The lights of a packet's hits with the shared equations (lighting_kernel.h) on eight lanes at
// a time: the hits in structure of arrays, one light's incidence at every lane, and the terms of
// one material with each light's shadow test folded into its scale (0: blocked or unlit).
constexpr int kLanes = TraceScene::kPacket;
static_assert(kLanes % simd::kLanes == 0);
struct HitLanes {
    alignas(32) float px[kLanes], py[kLanes], pz[kLanes];
    alignas(32) float nx[kLanes], ny[kLanes], nz[kLanes]; // unit shading normals on the ray's side
    alignas(32) float vx[kLanes], vy[kLanes], vz[kLanes]; // unit, towards the viewer
};
struct IncidenceLanes {
    alignas(32) float lx[kLanes], ly[kLanes], lz[kLanes], distance[kLanes], attenuation[kLanes], spot[kLanes];
    alignas(32) float scale[kLanes]; // attenuation x spot where the light reaches the hit, else 0
    // -1 where the light faces the hit's shading normal (n.l > 0, lambert's test) with a
    // non-zero attenuation x spot: the lanes that cast a shadow ray
    alignas(32) std::int32_t lit[kLanes];
};
// The terms a light batch writes: ambient, diffuse, specular, by colour channel.
struct TermLanes {
    alignas(32) float a[3][kLanes], d[3][kLanes], s[3][kLanes];
};

SHADE_SIMD_KERNEL void incidence_lanes(const kernel::LightParams& lp, const HitLanes& b, IncidenceLanes& out) {
    using F = simd::f32x8;
    for (int i = 0; i < kLanes; i += simd::kLanes) {
        const kernel::V3<F> p{simd::load(b.px + i), simd::load(b.py + i), simd::load(b.pz + i)};
        const kernel::Incidence<F> inc = kernel::incidence<F>(lp, p, MathMode::fast);
        simd::store(out.lx + i, inc.l.x);
        simd::store(out.ly + i, inc.l.y);
        simd::store(out.lz + i, inc.l.z);
        simd::store(out.distance + i, inc.distance);
        simd::store(out.attenuation + i, inc.attenuation);
        simd::store(out.spot + i, inc.spot);
        const kernel::V3<F> n{simd::load(b.nx + i), simd::load(b.ny + i), simd::load(b.nz + i)};
        const F scale = inc.attenuation * inc.spot;
        simd::store(out.scale + i, scale);
        simd::store(out.lit + i, kernel::casts_shadow(kernel::dot(n, inc.l), scale));
    }
}

// The ambient, diffuse and specular terms of material `m` (accepted by BatchShader) from every
// light, in the eight-lane halves set in `halves`: add_light_ambient and add_light_direct with
// the scale of `inc`, light by light in the scalar path's order.
SHADE_SIMD_KERNEL void material_lanes(const Material& m, const kernel::LightParams* lights, const IncidenceLanes* inc,
                                      std::size_t nlights, const Rgb& global_ambient, LightingEquation eq,
                                      const HitLanes& b, unsigned halves, TermLanes& out) {
    using F = simd::f32x8;
    using kernel::V3;
    for (int i = 0, half = 0; i < kLanes; i += simd::kLanes, ++half) {
        if (!((halves >> half) & 1)) continue;
        const V3<F> n{simd::load(b.nx + i), simd::load(b.ny + i), simd::load(b.nz + i)};
        const V3<F> v{simd::load(b.vx + i), simd::load(b.vy + i), simd::load(b.vz + i)};
        V3<F> ambient = kernel::splat3<F>(m.ambient * global_ambient), diffuse{F{}, F{}, F{}}, specular{F{}, F{}, F{}};
        for (std::size_t k = 0; k < nlights; ++k) {
            const kernel::LightParams& lp = lights[k];
            const IncidenceLanes& c = inc[k];
            const kernel::LightTerms lt = kernel::light_terms(m, lp.color);
            kernel::ambient(ambient, lt.ambient, simd::load(c.attenuation + i), simd::load(c.spot + i), eq);
            const V3<F> l{simd::load(c.lx + i), simd::load(c.ly + i), simd::load(c.lz + i)};
            const kernel::Direct<F> d = kernel::direct<F>(m, lt, l, simd::load(c.scale + i), n, v, MathMode::fast);
            diffuse = diffuse + d.diffuse;
            specular = specular + d.specular;
        }
        simd::store(out.a[0] + i, ambient.x);
        simd::store(out.a[1] + i, ambient.y);
        simd::store(out.a[2] + i, ambient.z);
        simd::store(out.d[0] + i, diffuse.x);
        simd::store(out.d[1] + i, diffuse.y);
        simd::store(out.d[2] + i, diffuse.z);
        simd::store(out.s[0] + i, specular.x);
        simd::store(out.s[1] + i, specular.y);
        simd::store(out.s[2] + i, specular.z);
    }
}

} // namespace

// N elements of T left uninitialised: a batch's per-lane values, each written (lane by lane, as
// the masks say) before it is read. Zeroing them (Vec3's default) cost about 2% of a frame (with the
// optional materials a SurfacePoint used to hold, about 8%: docs/raytracer.md#ray-packets).
// (A byte array: its storage implicitly creates the T objects that the writes then use, C++20.)
template <class T, int N> class Scratch {
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

  public:
    Scratch() {}
    operator T*() { return std::launder(reinterpret_cast<T*>(m_bytes)); }
    operator const T*() const { return std::launder(reinterpret_cast<const T*>(m_bytes)); }

  private:
    alignas(T) std::byte m_bytes[N * sizeof(T)];
};

// Storage for the materials of a batch's lanes, each constructed when first asked for (the lanes
// with textures; most hits have none, and a Material is 500 bytes).
template <int N> class LaneMaterials {
  public:
    LaneMaterials() {}
    ~LaneMaterials() {
        for (unsigned m = m_made; m; m &= m - 1) std::destroy_at(&m_v[std::countr_zero(m)]);
    }
    LaneMaterials(const LaneMaterials&) = delete;
    LaneMaterials& operator=(const LaneMaterials&) = delete;
    std::optional<Material>& operator[](unsigned k) {
        if (!((m_made >> k) & 1)) std::construct_at(&m_v[k]);
        m_made |= 1u << k;
        return m_v[k];
    }

  private:
    unsigned m_made = 0;
    union {
        std::optional<Material> m_v[N];
    };
};

// The set lanes of a batch, lowest first.
#define SHADE_FOR_LANES(k, mask)                                                                                       \
    for (unsigned k##_m = (mask), k = 0; k##_m; k##_m &= k##_m - 1)                                                    \
        if (k = static_cast<unsigned>(std::countr_zero(k##_m)); true)

template <int N>
void WhittedIntegrator::occluded(const Ray* ray, const float* t_max, unsigned active, bool* blocked) const {
    if constexpr (N == 1)
        blocked[0] = (active & 1) && m_accel.occluded(ray[0], t_max[0]);
    else
        m_accel.occluded_packet(ray, t_max, active, blocked);
}

Rgb WhittedIntegrator::radiance(const Ray& ray, int depth, Rgb weight, Rng& rng, std::uint64_t& rays,
                                bool* hit_geometry, float travelled) const {
    Rgb out;
    bool hit = false;
    radiance<1>(&ray, 1, depth, &weight, &rng, rays, &out, &hit, &travelled);
    if (hit_geometry) *hit_geometry = hit;
    return out;
}

template <int N>
void WhittedIntegrator::radiance(const Ray* ray, unsigned active, int depth, const Rgb* weight, Rng* rng,
                                 std::uint64_t& rays, Rgb* out, bool* hit_geometry, const float* travelled) const {
    static_assert(N == 1 || N == TraceScene::kPacket);
    rays += static_cast<unsigned>(std::popcount(active));
    std::optional<SurfaceHit> hit[N];
    if constexpr (N == 1)
        hit[0] = m_accel.intersect(ray[0]);
    else
        m_accel.intersect_packet(ray, active, hit);
    Scratch<SurfacePoint, N> sp;
    LaneMaterials<N> textured; // the textured materials of the lanes that have any
    const SurfaceHit* h[N];
    unsigned lit = 0; // the lanes that hit a surface
    SHADE_FOR_LANES(k, active) {
        if (hit_geometry) hit_geometry[k] = hit[k].has_value();
        if (!hit[k]) {
            out[k] = environment_radiance(m_scene.environment, ray[k].direction);
            continue;
        }
        lit |= 1u << k;
        h[k] = &*hit[k];
        surface_point(m_scene, *hit[k], ray[k].direction, sp[k]);
        if (needs_textures(sp[k], *hit[k]))
            add_textures(*hit[k], footprint(travelled[k] + hit[k]->t), sp[k], textured[k]);
    }
    Scratch<ShadingTerms, N> terms;
    local<N>(h, sp, lit, rng, rays, terms);
    SHADE_FOR_LANES(k, lit) out[k] = terms[k].total();

    if (depth < m_opt.max_depth) {
        // The mirror and refraction rays of every lane, then each set traced as a batch: every
        // lane still meets its random numbers in the order a single ray would (its local model,
        // its reflection's subtree, its refraction's subtree).
        Scratch<Ray, N> reflected, refracted;
        Scratch<Rgb, N> w_reflect, w_transmit, w_path;
        float next_travelled[N];
        unsigned reflect_lanes = 0, refract_lanes = 0;
        SHADE_FOR_LANES(k, lit) {
            const Material& m = sp[k].material();
            next_travelled[k] = travelled[k] + hit[k]->t;
            // Mirror and refraction directions need a normal facing the viewer: near silhouettes
            // an interpolated normal may not, and then the true one is used.
            const Vec3 nv = dot(sp[k].n, sp[k].v) > 0 ? sp[k].n : sp[k].ng;
            const float cos_i = std::max(dot(nv, sp[k].v), 0.0f);
            const Rgb f = fresnel_reflectance(m, cos_i, sp[k].front);
            w_reflect[k] = m.reflection * f;
            if (max_component(w_reflect[k] * weight[k]) > kMinPathWeight) {
                const Vec3 r = normalize(reflect(sp[k].v, nv));
                reflected[k] = {offset_origin(hit[k]->p, hit[k]->p_error, sp[k].ng, r), r};
                reflect_lanes |= 1u << k;
            }
            const bool conductor = m.fresnel == FresnelMode::conductor || m.fresnel == FresnelMode::conductor_approx;
            if (!conductor && max_component(m.transmission) > 0) {
                const float eta = sp[k].front ? m.ior : 1 / m.ior;
                if (const std::optional<Vec3> t = refract(sp[k].v, nv, eta)) {
                    w_transmit[k] =
                        m.fresnel == FresnelMode::none ? m.transmission : m.transmission * (Rgb{1, 1, 1} - f);
                    if (max_component(w_transmit[k] * weight[k]) > kMinPathWeight) {
                        refracted[k] = {offset_origin(hit[k]->p, hit[k]->p_error, sp[k].ng, *t), *t};
                        refract_lanes |= 1u << k;
                    }
                }
            }
        }
        const auto trace = [&](const Ray* next, unsigned lanes, const Rgb* w) {
            if (!lanes) return;
            Scratch<Rgb, N> got;
            SHADE_FOR_LANES(k, lanes) w_path[k] = weight[k] * w[k];
            if constexpr (N > 1) {
                // A batch goes on while enough lanes follow and the recursion is shallow (its
                // stack frames are N times a single ray's); the rest one ray at a time.
                if (std::popcount(lanes) >= kMinBatchLanes && depth < kMaxBatchDepth) {
                    radiance<N>(next, lanes, depth + 1, w_path, rng, rays, got, nullptr, next_travelled);
                } else {
                    SHADE_FOR_LANES(k, lanes)
                    radiance<1>(&next[k], 1, depth + 1, &w_path[k], &rng[k], rays, &got[k], nullptr,
                                &next_travelled[k]);
                }
            } else {
                radiance<1>(next, lanes, depth + 1, w_path, rng, rays, got, nullptr, next_travelled);
            }
            SHADE_FOR_LANES(k, lanes) out[k] += w[k] * got[k];
        };
        trace(reflected, reflect_lanes, w_reflect);
        trace(refracted, refract_lanes, w_transmit);
    }
    // The ray travelled inside this object's medium: Beer-Lambert over its length.
    SHADE_FOR_LANES(k, lit) {
        const Material& m = sp[k].material();
        if (!sp[k].front && max_component(m.absorption) > 0) out[k] *= exp(m.absorption * -hit[k]->t);
    }
}

ShadingTerms WhittedIntegrator::local(const SurfaceHit& h, const SurfacePoint& sp, Rng& rng,
                                      std::uint64_t& rays) const {
    const SurfaceHit* hp = &h;
    ShadingTerms t;
    local<1>(&hp, &sp, 1, &rng, rays, &t);
    return t;
}

template <int N>
void WhittedIntegrator::local(const SurfaceHit* const* h, const SurfacePoint* sp, unsigned active, Rng* rng,
                              std::uint64_t& rays, ShadingTerms* t) const {
    SHADE_FOR_LANES(k, active) {
        const Material& m = sp[k].material();
        t[k] = {emission_visible(sp[k]) ? m.emission : Rgb{0, 0, 0}, m.ambient * m_scene.ambient, {}, {}};
    }
    if (!active) return;
    // Per light (or light sample): each lane's shadow ray, then all of them cast together.
    Scratch<Ray, N> shadow;
    float distance[N]{};
    bool blocked[N];
    Scratch<LightIncidence, N> inc;
    Scratch<Vec3, N> origin; // one shadow-ray origin per hit serves every light (surface.h)
    SHADE_FOR_LANES(k, active) origin[k] = shadow_origin(*h[k], sp[k].ng, sp[k].front);
    const auto cast = [&](unsigned lanes) {
        rays += static_cast<unsigned>(std::popcount(lanes));
        occluded<N>(shadow, distance, lanes, blocked);
    };
    // Packets with point-like lights and fast math: the SIMD kernels; the rest light by light here.
    const bool batched = N == kLanes && m_batch_lights;
    if (batched) batch_lights(h, sp, active, origin, rays, t);
    for (const Light& light : batched ? std::span<const Light>{} : std::span<const Light>(m_scene.lights)) {
        const LightColor& c = light_color(light);
        const float radius = light_radius(light);
        // Most lights have no ambient part: then it adds nothing, and is not evaluated.
        const bool ambient = c.ambient != Rgb{};
        unsigned lanes = 0;
        SHADE_FOR_LANES(k, active) {
            inc[k] = light_incidence(light, h[k]->p, m_opt.math);
            if (ambient) add_light_ambient(t[k], sp[k].material(), c, inc[k], m_opt.lighting);
            if (radius > 0 || !kernel::casts_shadow(lambert(sp[k].n, inc[k].l), inc[k].attenuation * inc[k].spot))
                continue;
            shadow[k] = {origin[k], inc[k].l};
            distance[k] = inc[k].distance;
            lanes |= 1u << k;
        }
        if (radius <= 0) {
            cast(lanes);
            SHADE_FOR_LANES(k, lanes)
            if (!blocked[k]) add_light_direct(t[k], sp[k].material(), c, inc[k], sp[k].n, sp[k].v, 1.0f, m_opt.math);
            continue;
        }
        // A spherical light: stratified samples over the cone of directions it subtends.
        const int count = m_opt.light_samples;
        for (int s = 0; s < count; ++s) {
            lanes = 0;
            SHADE_FOR_LANES(k, active) {
                const Vec2 u = stratified(s, count, rng[k].uniform(), rng[k].uniform());
                const Vec3 point = sample_sphere_light_point(light_position(light), radius, h[k]->p, u);
                inc[k] = light_incidence(light, h[k]->p, point, m_opt.math);
                if (!kernel::casts_shadow(lambert(sp[k].n, inc[k].l), inc[k].attenuation * inc[k].spot)) continue;
                shadow[k] = {origin[k], inc[k].l};
                distance[k] = inc[k].distance;
                lanes |= 1u << k;
            }
            cast(lanes);
            SHADE_FOR_LANES(k, lanes)
            if (!blocked[k])
                add_light_direct(t[k], sp[k].material(), c, inc[k], sp[k].n, sp[k].v, 1.0f / static_cast<float>(count),
                                 m_opt.math);
        }
    }
    if (m_env_light) {
        // The environment as a light (theory.md#environment-lighting): directions importance-sampled
        // by its radiance, stratified; each unblocked one adds f L cos / pdf, which in the lecture's
        // units is add_light_direct with colour L and weight 1 / (pi pdf count).
        const int count = m_opt.light_samples;
        Scratch<Rgb, N> l;
        float pdf[N];
        for (int s = 0; s < count; ++s) {
            unsigned lanes = 0;
            SHADE_FOR_LANES(k, active) {
                const Vec2 u = stratified(s, count, rng[k].uniform(), rng[k].uniform());
                pdf[k] = 0;
                const Vec3 wi = m_env.sample(u, pdf[k]);
                if (!(pdf[k] > 0) || lambert(sp[k].n, wi) <= 0) continue;
                l[k] = m_env.radiance(wi);
                if (max_component(l[k]) <= 0) continue;
                shadow[k] = {origin[k], wi};
                distance[k] = INFINITY;
                lanes |= 1u << k;
            }
            cast(lanes);
            SHADE_FOR_LANES(k, lanes) {
                if (blocked[k]) continue;
                LightIncidence env;
                env.l = shadow[k].direction;
                add_light_direct(t[k], sp[k].material(), LightColor{{0, 0, 0}, l[k], l[k]}, env, sp[k].n, sp[k].v,
                                 1 / (kPi * pdf[k] * static_cast<float>(count)), m_opt.math);
            }
        }
    }
}

void WhittedIntegrator::batch_lights(const SurfaceHit* const* h, const SurfacePoint* sp, unsigned active,
                                     const Vec3* origin, std::uint64_t& rays, ShadingTerms* t) const {
    constexpr int N = kLanes;
    HitLanes b;
    for (int k = 0; k < N; ++k) {
        const bool on = (active >> k) & 1;
        const Vec3 p = on ? h[k]->p : Vec3{}, n = on ? sp[k].n : Vec3{}, v = on ? sp[k].v : Vec3{};
        b.px[k] = p.x, b.py[k] = p.y, b.pz[k] = p.z;
        b.nx[k] = n.x, b.ny[k] = n.y, b.nz[k] = n.z;
        b.vx[k] = v.x, b.vy[k] = v.y, b.vz[k] = v.z;
    }
    // Per light: its incidence at every lane, the shadow rays of the lanes it lights, cast together
    // as lanes (every hit's one origin, the light's directions and distances as incidence_lanes
    // wrote them).
    const std::size_t nlights = m_light_params.size();
    IncidenceLanes inc[kMaxBatchLights];
    TraceScene::RayLanes shadow;
    for (int k = 0; k < N; ++k) {
        const Vec3 o = (active >> k) & 1 ? origin[k] : Vec3{};
        shadow.ox[k] = o.x, shadow.oy[k] = o.y, shadow.oz[k] = o.z;
    }
    constexpr std::size_t lanes_size = sizeof(float) * N;
    bool blocked[N];
    for (std::size_t i = 0; i < nlights; ++i) {
        IncidenceLanes& c = inc[i];
        incidence_lanes(m_light_params[i], b, c);
        unsigned lanes = 0;
        for (int k = 0; k < N; ++k) lanes |= (static_cast<unsigned>(c.lit[k]) & 1u) << k;
        lanes &= active;
        if (lanes) {
            std::memcpy(shadow.dx, c.lx, lanes_size);
            std::memcpy(shadow.dy, c.ly, lanes_size);
            std::memcpy(shadow.dz, c.lz, lanes_size);
            std::memcpy(shadow.t_max, c.distance, lanes_size);
            rays += static_cast<unsigned>(std::popcount(lanes));
            m_accel.occluded_packet(shadow, lanes, blocked);
        }
        // (A lane outside `lanes` gives 0 without reading `blocked`.)
        for (int k = 0; k < N; ++k) c.scale[k] = (lanes >> k) & 1 && !blocked[k] ? c.scale[k] : 0.0f;
    }
    // Then the terms, material by material: the lanes of one the kernel takes eight at a time, the
    // rest (textured, pbr, Fresnel-weighted highlights) lane by lane through the scalar functions.
    unsigned todo = active;
    while (todo) {
        const auto k0 = static_cast<unsigned>(std::countr_zero(todo));
        const Material* base = sp[k0].base;
        if (sp[k0].with_textures || !BatchShader::accepts(*base)) {
            todo &= todo - 1;
            const Material& m = sp[k0].material();
            for (std::size_t i = 0; i < nlights; ++i) {
                const IncidenceLanes& c = inc[i];
                const LightColor& col = m_light_params[i].color;
                LightIncidence li;
                li.l = {c.lx[k0], c.ly[k0], c.lz[k0]};
                li.distance = c.distance[k0];
                li.attenuation = c.attenuation[k0];
                li.spot = c.spot[k0];
                if (col.ambient != Rgb{}) add_light_ambient(t[k0], m, col, li, m_opt.lighting);
                if (c.scale[k0] != 0) add_light_direct(t[k0], m, col, li, sp[k0].n, sp[k0].v, 1.0f, m_opt.math);
            }
            continue;
        }
        unsigned group = 0;
        SHADE_FOR_LANES(k, todo) if (sp[k].base == base && !sp[k].with_textures) group |= 1u << k;
        todo &= ~group;
        unsigned halves = 0;
        for (int half = 0; half < N / simd::kLanes; ++half)
            if ((group >> (half * simd::kLanes)) & ((1u << simd::kLanes) - 1)) halves |= 1u << half;
        TermLanes out;
        material_lanes(*base, m_light_params.data(), inc, nlights, m_scene.ambient, m_opt.lighting, b, halves, out);
        SHADE_FOR_LANES(k, group) {
            t[k].ambient = {out.a[0][k], out.a[1][k], out.a[2][k]};
            t[k].diffuse = {out.d[0][k], out.d[1][k], out.d[2][k]};
            t[k].specular = {out.s[0][k], out.s[1][k], out.s[2][k]};
        }
    }
}

template void WhittedIntegrator::radiance<TraceScene::kPacket>(const Ray*, unsigned, int, const Rgb*, Rng*,
                                                               std::uint64_t&, Rgb*, bool*, const float*) const;

namespace {

// The directions of a block's pinhole camera rays through image positions (x, y), eight lanes at
// a time: camera_ray's (pinhole_direction), bit for bit.
struct CameraLanes {
    alignas(32) float x[kLanes], y[kLanes], dx[kLanes], dy[kLanes], dz[kLanes];
};
SHADE_SIMD_KERNEL void pinhole_lanes(const CameraMatrices& cam, int width, int height, CameraLanes& c) {
    for (int i = 0; i < kLanes; i += simd::kLanes) {
        simd::f32x8 dx, dy, dz;
        pinhole_direction(cam, simd::load(c.x + i), simd::load(c.y + i), width, height, dx, dy, dz);
        simd::store(c.dx + i, dx);
        simd::store(c.dy + i, dy);
        simd::store(c.dz + i, dz);
    }
}

// The pixels of one tile, in blocks of N (1x1, or 4x4 for packets) traced together.
template <int N>
void trace_tile(const WhittedIntegrator& integrator, const Scene& scene, const CameraMatrices& cam,
                const RenderOptions& opt, int x0, int y0, Film& film, std::uint64_t& rays) {
    constexpr int bw = N == 1 ? 1 : 4, bh = N / bw;
    static_assert(kTile % bw == 0 && kTile % bh == 0);
    const int width = opt.width, height = opt.height;
    const int x1 = std::min(width, x0 + kTile), y1 = std::min(height, y0 + kTile);
    const bool pinhole = opt.spp == 1 && scene.camera.type == Camera::Type::perspective && !(scene.camera.aperture > 0);
    for (int by = y0; by < y1; by += bh)
        for (int bx = x0; bx < x1; bx += bw) {
            unsigned active = 0;
            std::uint64_t pixel[N];
            Scratch<Rgb, N> sum, weight;
            int covered[N];
            float travelled[N];
            for (int k = 0; k < N; ++k) {
                const int x = bx + k % bw, y = by + k / bw;
                if (x < x1 && y < y1) active |= 1u << k;
                pixel[k] = static_cast<std::uint64_t>(y) * width + x;
                sum[k] = {0, 0, 0};
                weight[k] = {1, 1, 1};
                covered[k] = 0;
                travelled[k] = 0;
            }
            for (int s = 0; s < opt.spp; ++s) {
                Rng rng[N];
                Scratch<Ray, N> ray;
                Scratch<Rgb, N> l;
                bool hit[N];
                if (N == kLanes && pinhole) {
                    // One sample through each pixel centre of a pinhole: the block's directions at once.
                    CameraLanes c;
                    for (int k = 0; k < N; ++k) {
                        c.x[k] = static_cast<float>(bx + k % bw) + 0.5f;
                        c.y[k] = static_cast<float>(by + k / bw) + 0.5f;
                    }
                    pinhole_lanes(cam, width, height, c);
                    SHADE_FOR_LANES(k, active) {
                        // The camera draws none here: the random numbers are the lights' alone.
                        if (integrator.draws_random_numbers())
                            rng[k] = Rng(pixel[k], static_cast<std::uint64_t>(s), opt.seed);
                        ray[k] = {scene.camera.position, {c.dx[k], c.dy[k], c.dz[k]}};
                    }
                } else {
                    SHADE_FOR_LANES(k, active) {
                        rng[k] = Rng(pixel[k], static_cast<std::uint64_t>(s), opt.seed);
                        // One sample: the pixel centre. More: stratified jittered over the pixel (box filter).
                        const Vec2 u = opt.spp == 1 ? Vec2{0.5f, 0.5f}
                                                    : stratified(s, opt.spp, rng[k].uniform(), rng[k].uniform());
                        const Vec2 lens =
                            scene.camera.aperture > 0 ? Vec2{rng[k].uniform(), rng[k].uniform()} : Vec2{0.5f, 0.5f};
                        ray[k] =
                            camera_ray(scene.camera, cam, static_cast<float>(bx + static_cast<int>(k) % bw) + u.x,
                                       static_cast<float>(by + static_cast<int>(k) / bw) + u.y, width, height, lens);
                    }
                }
                integrator.radiance<N>(ray, active, 0, weight, rng, rays, l, hit, travelled);
                SHADE_FOR_LANES(k, active) {
                    sum[k] += l[k];
                    covered[k] += hit[k];
                }
            }
            SHADE_FOR_LANES(k, active) {
                film.pixels[pixel[k]] = sum[k] / static_cast<float>(opt.spp);
                film.alpha[pixel[k]] = static_cast<float>(covered[k]) / static_cast<float>(opt.spp);
            }
        }
}

} // namespace

Film render_whitted(const TraceScene& accel, const Scene& scene, const RenderOptions& opt, const ProgressFn& progress,
                    TraceStats* stats, bool packets) {
    const int width = opt.width, height = opt.height;
    Film film(width, height);
    film.alpha.assign(film.pixels.size(), 0.0f);
    const CameraMatrices cam = camera_matrices(scene, width, height);
    std::atomic<std::uint64_t> total_rays{0};
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        const WhittedIntegrator integrator(scene, accel, opt);
        const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
        std::atomic<int> done{0};
        std::mutex progress_mutex;
        tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
            if (tile % opt.tile_stride != opt.tile_offset) return; // another process's part of the frame
            std::uint64_t rays = 0;
            const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
            if (packets)
                trace_tile<TraceScene::kPacket>(integrator, scene, cam, opt, x0, y0, film, rays);
            else
                trace_tile<1>(integrator, scene, cam, opt, x0, y0, film, rays);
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

} // namespace detail

Film render_trace(const Scene& scene, const RenderOptions& opt, const ProgressFn& progress, TraceStats* stats) {
    // Built in an arena of the frame's thread count (Embree's build uses its threads); the frame
    // then runs in the arena the other overload makes.
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    const auto accel = arena.execute([&] { return std::make_unique<TraceScene>(scene); });
    return render_trace(*accel, scene, opt, progress, stats);
}

Film render_trace(const TraceScene& accel, const Scene& scene, const RenderOptions& opt, const ProgressFn& progress,
                  TraceStats* stats) {
    return detail::render_whitted(accel, scene, opt, progress, stats, true);
}

} // namespace shade
