// The Whitted ray tracer (whitted.h, docs/raytracer.md): recursion over mirror and refraction
// rays, shadow rays towards every light (stratified over spherical lights), parallel over 16x16
// tiles. Every pixel sample seeds its own random numbers, so the picture is the same for any
// thread count.
#include "whitted.h"

#include <atomic>
#include <memory>
#include <mutex>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "shade/light_sampling.h"

namespace shade {

namespace detail {

namespace {
// Branches whose path weight falls below this are not traced (docs/raytracer.md#recursion).
constexpr float kMinPathWeight = 1e-4f;
constexpr int kTile = 16;

} // namespace

Rgb WhittedIntegrator::radiance(const Ray& ray, int depth, Rgb weight, Rng& rng, std::uint64_t& rays,
                                bool* hit_geometry, float travelled) const {
    ++rays;
    const std::optional<SurfaceHit> hit = m_accel.intersect(ray);
    if (hit_geometry) *hit_geometry = hit.has_value();
    if (!hit) return environment_radiance(m_scene.environment, ray.direction);
    SurfacePoint sp;
    surface_point(m_scene, *hit, ray.direction, footprint(travelled + hit->t), sp);
    const Material& m = sp.material();
    const float next_travelled = travelled + hit->t;

    Rgb result = local(*hit, sp, rng, rays).total();
    if (depth < m_opt.max_depth) {
        // Mirror and refraction directions need a normal facing the viewer: near silhouettes an
        // interpolated normal may not, and then the true one is used.
        const Vec3 nv = dot(sp.n, sp.v) > 0 ? sp.n : sp.ng;
        const float cos_i = std::max(dot(nv, sp.v), 0.0f);
        const Rgb f = fresnel_reflectance(m, cos_i, sp.front);
        const Rgb w_reflect = m.reflection * f;
        if (max_component(w_reflect * weight) > kMinPathWeight) {
            const Vec3 r = normalize(reflect(sp.v, nv));
            const Ray next{offset_ray_origin(hit->p, hit->p_error, sp.ng, r), r};
            result += w_reflect * radiance(next, depth + 1, weight * w_reflect, rng, rays, nullptr, next_travelled);
        }
        const bool conductor = m.fresnel == FresnelMode::conductor || m.fresnel == FresnelMode::conductor_approx;
        if (!conductor && max_component(m.transmission) > 0) {
            const float eta = sp.front ? m.ior : 1 / m.ior;
            if (const std::optional<Vec3> t = refract(sp.v, nv, eta)) {
                const Rgb w_transmit =
                    m.fresnel == FresnelMode::none ? m.transmission : m.transmission * (Rgb{1, 1, 1} - f);
                if (max_component(w_transmit * weight) > kMinPathWeight) {
                    const Ray next{offset_ray_origin(hit->p, hit->p_error, sp.ng, *t), *t};
                    result +=
                        w_transmit * radiance(next, depth + 1, weight * w_transmit, rng, rays, nullptr, next_travelled);
                }
            }
        }
    }
    // The ray travelled inside this object's medium: Beer-Lambert over its length.
    if (!sp.front && max_component(m.absorption) > 0) result *= exp(m.absorption * -hit->t);
    return result;
}

ShadingTerms WhittedIntegrator::local(const SurfaceHit& h, const SurfacePoint& sp, Rng& rng,
                                      std::uint64_t& rays) const {
    const Material& m = sp.material();
    ShadingTerms t{emission_visible(sp) ? m.emission : Rgb{0, 0, 0}, m.ambient * m_scene.ambient, {}, {}};
    for (const Light& light : m_scene.lights) {
        const LightColor& c = light_color(light);
        const LightIncidence inc = light_incidence(light, h.p, m_opt.math);
        add_light_ambient(t, m, c, inc, m_opt.lighting);
        const float radius = light_radius(light);
        if (radius <= 0) {
            if (lambert(sp.n, inc.l) <= 0 || inc.attenuation * inc.spot == 0) continue;
            ++rays;
            const bool blocked = m_accel.occluded({shadow_origin(h, sp.ng, inc.l, sp.front), inc.l}, inc.distance);
            if (!blocked) add_light_direct(t, m, c, inc, sp.n, sp.v, 1.0f, m_opt.math);
            continue;
        }
        // A spherical light: stratified samples over the cone of directions it subtends.
        const int count = m_opt.light_samples;
        for (int s = 0; s < count; ++s) {
            const Vec2 u = stratified(s, count, rng.uniform(), rng.uniform());
            const LightSample ls = sample_light(light, h.p, u);
            const LightIncidence li = light_incidence(light, h.p, ls.point, m_opt.math);
            if (lambert(sp.n, li.l) <= 0 || li.attenuation * li.spot == 0) continue;
            ++rays;
            if (!m_accel.occluded({shadow_origin(h, sp.ng, li.l, sp.front), li.l}, li.distance))
                add_light_direct(t, m, c, li, sp.n, sp.v, 1.0f / static_cast<float>(count), m_opt.math);
        }
    }
    if (m_env_light) {
        // The environment as a light (theory.md#environment-lighting): directions importance-sampled
        // by its radiance, stratified; each unblocked one adds f L cos / pdf, which in the lecture's
        // units is add_light_direct with colour L and weight 1 / (pi pdf count).
        const int count = m_opt.light_samples;
        for (int s = 0; s < count; ++s) {
            const Vec2 u = stratified(s, count, rng.uniform(), rng.uniform());
            float pdf = 0;
            const Vec3 wi = m_env.sample(u, pdf);
            if (!(pdf > 0) || lambert(sp.n, wi) <= 0) continue;
            const Rgb l = m_env.radiance(wi);
            if (max_component(l) <= 0) continue;
            ++rays;
            if (m_accel.occluded({shadow_origin(h, sp.ng, wi, sp.front), wi}, INFINITY)) continue;
            LightIncidence inc;
            inc.l = wi;
            add_light_direct(t, m, LightColor{{0, 0, 0}, l, l}, inc, sp.n, sp.v,
                             1 / (kPi * pdf * static_cast<float>(count)), m_opt.math);
        }
    }
    return t;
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
    const int width = opt.width, height = opt.height;
    Film film(width, height);
    film.alpha.assign(film.pixels.size(), 0.0f);
    const CameraMatrices cam =
        camera_matrices(scene.camera, static_cast<float>(width) / static_cast<float>(height), scene.bounds());
    std::atomic<std::uint64_t> total_rays{0};
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        const detail::WhittedIntegrator integrator(scene, accel, opt);
        const int tiles_x = (width + detail::kTile - 1) / detail::kTile,
                  tiles_y = (height + detail::kTile - 1) / detail::kTile;
        std::atomic<int> done{0};
        std::mutex progress_mutex;
        tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
            if (tile % opt.tile_stride != opt.tile_offset) return; // another process's part of the frame
            std::uint64_t rays = 0;
            const int x0 = (tile % tiles_x) * detail::kTile, y0 = (tile / tiles_x) * detail::kTile;
            for (int y = y0; y < std::min(height, y0 + detail::kTile); ++y)
                for (int x = x0; x < std::min(width, x0 + detail::kTile); ++x) {
                    Rgb sum{0, 0, 0};
                    int covered = 0;
                    const std::uint64_t pixel = static_cast<std::uint64_t>(y) * width + x;
                    for (int s = 0; s < opt.spp; ++s) {
                        detail::Rng rng(pixel, static_cast<std::uint64_t>(s), opt.seed);
                        // One sample: the pixel centre. More: stratified jittered over the pixel (box filter).
                        const Vec2 u = opt.spp == 1 ? Vec2{0.5f, 0.5f}
                                                    : detail::stratified(s, opt.spp, rng.uniform(), rng.uniform());
                        const Vec2 lens =
                            scene.camera.aperture > 0 ? Vec2{rng.uniform(), rng.uniform()} : Vec2{0.5f, 0.5f};
                        const Ray ray = camera_ray(scene.camera, cam, static_cast<float>(x) + u.x,
                                                   static_cast<float>(y) + u.y, width, height, lens);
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

} // namespace shade
