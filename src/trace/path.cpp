// The path tracer (include/shade/path.h, docs/pathtracer.md): a unidirectional estimator of
// the rendering equation (Kajiya 1986) with next-event estimation at every vertex: one delta
// light chosen by its unshadowed contribution, plus one emitter or the environment chosen by
// power and weighted against BSDF sampling by the power heuristic (Veach 1997, ch. 9); Russian
// roulette after three bounces. Pixels own
// their accumulators, and each adds its samples in sample order, in blocks of kBlockSamples
// summed from zero and then added to the total in block order, so the film is the same for any
// thread count, any split into passes and any split of the blocks over processes.
#include "shade/path.h"

#include <chrono>
#include <cstring>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "lights.h"
#include "sampling.h"
#include "shade/bsdf.h"
#include "surface.h"

namespace shade {

namespace {
constexpr int kTile = 16;
constexpr int kRouletteDepth = 3; // bounces before Russian roulette may end a path

// a^2 / (a^2 + b^2), in a form that does not overflow for the huge densities of grazing lights.
float power_heuristic(float a, float b) {
    if (!(a > 0)) return 0;
    const float r = b / a;
    return 1 / (1 + r * r);
}
} // namespace

struct PathTracer::Impl {
    const Scene& scene;
    RenderOptions opt;
    mutable tbb::task_arena arena; // execute() is not const; the tracer shares it across calls
    std::unique_ptr<TraceScene> accel;
    std::unique_ptr<detail::LightSet> lights;
    CameraMatrices cam;
    detail::Footprint footprint;
    // Per pixel: the sums of the samples and of their squares (3 channels each) and the hits,
    // over the completed blocks (closed) and over the samples of the block under way (open).
    struct Sums {
        std::vector<double> sum, sum_sq, hits;
    };
    Sums closed, open;
    Sums backup_closed, backup_open; // the state before a cancellable pass (kept: no allocation per pass)
    int samples = 0;
    std::atomic<std::uint64_t> rays{0};
    double build_seconds = 0;

    Impl(const Scene& s, const RenderOptions& o)
        : scene(s), opt(o), arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic),
          cam(camera_matrices(s, o.width, o.height)), footprint(s.camera, o.height, 1) {
        const auto t0 = std::chrono::steady_clock::now();
        arena.execute([&] {
            accel = std::make_unique<TraceScene>(scene);
            lights = std::make_unique<detail::LightSet>(scene);
        });
        build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::size_t n = static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height);
        for (Sums* a : {&closed, &open}) {
            a->sum.assign(3 * n, 0.0);
            a->sum_sq.assign(3 * n, 0.0);
            a->hits.assign(n, 0.0);
        }
    }

    // Sample k of pixel (x, y), added to the sums at s, q (3 each) and h.
    void add_sample(int x, int y, int k, double* s, double* q, double* h, std::uint64_t& n_rays) const {
        const int width = opt.width, height = opt.height;
        const std::size_t pixel = static_cast<std::size_t>(y) * width + x;
        detail::SobolSampler sampler(pixel, static_cast<std::uint32_t>(k), opt.seed);
        const Vec2 u = sampler.next2();
        const Vec2 lens = scene.camera.aperture > 0 ? sampler.next2() : Vec2{0.5f, 0.5f};
        const Ray ray = camera_ray(scene.camera, cam, static_cast<float>(x) + u.x, static_cast<float>(y) + u.y, width,
                                   height, lens);
        bool covered = false;
        Rgb c = radiance(ray, sampler, n_rays, covered);
        if (!is_finite(c)) c = {0, 0, 0}; // a NaN or inf sample would poison the mean
        for (int ch = 0; ch < 3; ++ch) {
            s[ch] += c[ch];
            q[ch] += static_cast<double>(c[ch]) * c[ch];
        }
        *h += covered ? 1.0 : 0.0;
    }

    // Runs `f(x0, y0, x1, y1)` over the image's tiles in parallel, with the progress and cancel
    // protocol of render_pass; returns false when cancelled.
    template <class F> bool for_tiles(F&& f, const ProgressFn& progress, const std::atomic<bool>* cancel) const {
        const int width = opt.width, height = opt.height;
        const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
        std::atomic<int> done{0};
        std::mutex progress_mutex;
        arena.execute([&] {
            tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
                if (cancel && cancel->load(std::memory_order_relaxed)) return;
                const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
                f(x0, y0, std::min(width, x0 + kTile), std::min(height, y0 + kTile));
                const int d = ++done;
                if (progress) {
                    std::unique_lock lock(progress_mutex, std::try_to_lock);
                    if (lock.owns_lock()) progress(static_cast<float>(d) / static_cast<float>(tiles_x * tiles_y));
                }
            });
        });
        return !(cancel && cancel->load());
    }

    // The MIS weight of emission found by a BSDF sample of density `bsdf_pdf` that a light sample
    // would have found with density `light_pdf`.
    float bsdf_hit_weight(bool delta, float bsdf_pdf, float light_pdf) const {
        if (delta) return 1;
        switch (opt.path_sampling) {
        case PathSampling::mis:
            return power_heuristic(bsdf_pdf, light_pdf);
        case PathSampling::light:
            return light_pdf > 0 ? 0.0f : 1.0f; // what no light sample can find still counts
        case PathSampling::bsdf:
            return 1;
        }
        return 1;
    }

    // Radiance arriving along a camera ray; `covered` tells whether it hit geometry.
    Rgb radiance(Ray ray, detail::SobolSampler& sampler, std::uint64_t& n_rays, bool& covered) const {
        Rgb l{0, 0, 0}, beta{1, 1, 1};
        bool delta = true; // the last bounce was the camera or a delta lobe
        float prev_pdf = 0;
        Vec3 prev_p{};
        float travelled = 0;
        detail::SurfacePoint sp;
        std::optional<Material> textured;
        for (int depth = 0;; ++depth) {
            ++n_rays;
            const std::optional<SurfaceHit> hit = accel->intersect(ray);
            if (depth == 0) covered = hit.has_value();
            if (!hit) {
                if (has_environment(scene.environment)) {
                    const float w = bsdf_hit_weight(delta, prev_pdf, lights->pdf_environment(ray.direction));
                    l += beta * environment_radiance(scene.environment, ray.direction) * w;
                }
                break;
            }
            travelled += hit->t;
            detail::surface_point(scene, *hit, ray.direction, footprint.side(travelled), sp, textured);
            const Material& m = sp.material();
            // The segment just travelled was inside this object's medium: Beer-Lambert.
            if (!sp.front && max_component(m.absorption) > 0) beta *= detail::exp(m.absorption * -hit->t);
            if (max_component(m.emission) > 0 && detail::emission_visible(sp)) {
                if (delta) {
                    l += beta * m.emission; // seen by the camera or through a mirror: at the footprint's mip level
                } else {
                    // Weighted against the light sample that could have found it, and the emission
                    // that sample would see (the finest mip level), so both estimate one integrand.
                    const Vec2 b{hit->barycentric.y, hit->barycentric.z};
                    const float w = bsdf_hit_weight(false, prev_pdf,
                                                    lights->pdf_emitter(hit->object, hit->primitive, prev_p, hit->p));
                    l += beta * lights->emission(hit->object, hit->primitive, b) * w;
                }
            }
            if (depth > opt.max_depth) break;

            // Near silhouettes an interpolated normal may face away from the viewer; the BSDF then
            // takes the true one, as the Whitted tracer's mirror and refraction do.
            const Vec3 n = dot(sp.n, sp.v) > 0 ? sp.n : sp.ng;
            sp.n = n;
            const Bsdf bsdf(m, n, sp.ng, sp.v, sp.front);
            if (bsdf.has_smooth()) l += beta * direct(*hit, sp, bsdf, sampler, n_rays);

            const float u_lobe = sampler.next1();
            const std::optional<BsdfSample> bs = bsdf.sample(u_lobe, sampler.next2());
            if (!bs) break;
            beta *= bs->weight;
            delta = bs->delta;
            prev_pdf = bs->pdf;
            prev_p = hit->p;
            if (opt.russian_roulette && depth + 1 >= kRouletteDepth) {
                const float q = std::min(0.95f, max_component(beta));
                if (sampler.next1() >= q) break;
                beta = beta / q;
            }
            if (!(max_component(beta) > 0)) break;
            ray = {offset_ray_origin(hit->p, hit->p_error, sp.ng, bs->wi), bs->wi};
        }
        return l;
    }

    // Next-event estimation at a vertex: one delta light and one emitter or the environment.
    Rgb direct(const SurfaceHit& h, const detail::SurfacePoint& sp, const Bsdf& bsdf, detail::SobolSampler& sampler,
               std::uint64_t& n_rays) const {
        Rgb l{0, 0, 0};
        // Delta lights: one shadow ray, towards one light chosen in proportion to its unshadowed
        // contribution f Li |cos| here (weighted reservoir sampling with one uniform number), so
        // the estimate is exact wherever nothing casts a shadow.
        float u = sampler.next1(), total = 0, chosen_w = 0;
        Rgb chosen_c{0, 0, 0};
        LightSample chosen;
        for (const Light& light : lights->delta_lights()) {
            const LightSample ls = sample_light(light, h.p, sampler.next2(), opt.math);
            if (max_component(ls.radiance) <= 0) continue;
            const Rgb c = bsdf.eval(ls.wi) * ls.radiance * std::abs(dot(sp.n, ls.wi));
            const float w = c.x + c.y + c.z;
            if (!(w > 0)) continue;
            total += w;
            const float p = w / total;
            if (u < p) {
                chosen = ls;
                chosen_c = c;
                chosen_w = w;
                u = std::min(u / p, 0x1.fffffep-1f);
            } else {
                u = std::min((u - p) / (1 - p), 0x1.fffffep-1f);
            }
        }
        if (chosen_w > 0) {
            ++n_rays;
            if (!accel->occluded({detail::shadow_origin(h, sp.ng, chosen.wi, sp.front), chosen.wi}, chosen.distance))
                l += chosen_c * (total / chosen_w);
        }
        if (!lights->has_emitters() || opt.path_sampling == PathSampling::bsdf) return l;
        const float u_choose = sampler.next1();
        const std::optional<LightSample> ls = lights->sample(h.p, u_choose, sampler.next2());
        if (!ls) return l;
        const Rgb f = bsdf.eval(ls->wi);
        if (max_component(f) <= 0 || max_component(ls->radiance) <= 0) return l;
        const Vec3 o = detail::shadow_origin(h, sp.ng, ls->wi, sp.front);
        ++n_rays;
        if (std::isfinite(ls->distance)) {
            // Aim from the shadow ray's own origin at the sampled point and stop just short of it,
            // so the emitter does not occlude itself.
            const Vec3 to = ls->point - o;
            const float d = length(to);
            if (accel->occluded({o, to / d}, d * (1 - 1e-4f))) return l;
        } else if (accel->occluded({o, ls->wi}, INFINITY)) {
            return l;
        }
        const float w = opt.path_sampling == PathSampling::mis ? power_heuristic(ls->pdf, bsdf.pdf(ls->wi)) : 1.0f;
        return l + f * ls->radiance * (std::abs(dot(sp.n, ls->wi)) * w / ls->pdf);
    }
};

PathTracer::PathTracer(const Scene& scene, const RenderOptions& options)
    : m_impl(std::make_unique<Impl>(scene, options)) {}
PathTracer::~PathTracer() = default;

bool PathTracer::render_pass(int count, const ProgressFn& progress, const std::atomic<bool>* cancel) {
    Impl& im = *m_impl;
    if (count <= 0) return true;
    constexpr int B = kBlockSamples;
    // With a way to cancel, keep the accumulators as they were before the pass to restore them
    // (copied into buffers that live across passes).
    if (cancel) im.backup_closed = im.closed, im.backup_open = im.open;
    const std::uint64_t keep_rays = im.rays;
    const int first = im.samples, width = im.opt.width;
    const bool completed = im.for_tiles(
        [&](int x0, int y0, int x1, int y1) {
            std::uint64_t n_rays = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const std::size_t pixel = static_cast<std::size_t>(y) * width + x;
                    double* s = &im.open.sum[3 * pixel];
                    double* q = &im.open.sum_sq[3 * pixel];
                    double* h = &im.open.hits[pixel];
                    for (int k = first; k < first + count; ++k) {
                        im.add_sample(x, y, k, s, q, h, n_rays);
                        if ((k + 1) % B != 0) continue;
                        // The block is complete: into the total, in block order; the next starts at zero.
                        double* cs = &im.closed.sum[3 * pixel];
                        double* cq = &im.closed.sum_sq[3 * pixel];
                        for (int ch = 0; ch < 3; ++ch) cs[ch] += s[ch], cq[ch] += q[ch], s[ch] = 0, q[ch] = 0;
                        im.closed.hits[pixel] += *h;
                        *h = 0;
                    }
                }
            im.rays += n_rays;
        },
        progress, cancel);
    if (!completed) {
        std::swap(im.closed, im.backup_closed);
        std::swap(im.open, im.backup_open);
        im.rays = keep_rays;
        return false;
    }
    im.samples += count;
    return true;
}

BlockSums PathTracer::render_block(int k, int count) const {
    const Impl& im = *m_impl;
    if (k < 0 || count <= 0 || count > kBlockSamples)
        throw std::invalid_argument("render_block: block " + std::to_string(k) + " of " + std::to_string(count) +
                                    " samples");
    const int width = im.opt.width;
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(im.opt.height);
    BlockSums b;
    b.first = k * kBlockSamples;
    b.count = count;
    b.sum.assign(3 * n, 0.0);
    b.sum_sq.assign(3 * n, 0.0);
    b.hits.assign(n, 0.0);
    std::atomic<std::uint64_t> rays{0};
    im.for_tiles(
        [&](int x0, int y0, int x1, int y1) {
            std::uint64_t n_rays = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const std::size_t pixel = static_cast<std::size_t>(y) * width + x;
                    for (int s = b.first; s < b.first + count; ++s)
                        im.add_sample(x, y, s, &b.sum[3 * pixel], &b.sum_sq[3 * pixel], &b.hits[pixel], n_rays);
                }
            rays += n_rays;
        },
        {}, nullptr);
    b.rays = rays;
    return b;
}

void PathTracer::add_block(const BlockSums& b) {
    Impl& im = *m_impl;
    const std::size_t n = im.closed.hits.size();
    if (b.first != im.samples || im.samples % kBlockSamples != 0 || b.count <= 0 || b.count > kBlockSamples ||
        b.sum.size() != 3 * n || b.sum_sq.size() != 3 * n || b.hits.size() != n)
        throw std::invalid_argument("add_block: block of samples [" + std::to_string(b.first) + ", " +
                                    std::to_string(b.first + b.count) + ") does not follow " +
                                    std::to_string(im.samples) + " samples or does not fit the film");
    if (b.count < kBlockSamples) { // the partial last block: kept apart, as render_pass keeps it
        im.open.sum = b.sum;
        im.open.sum_sq = b.sum_sq;
        im.open.hits = b.hits;
    } else {
        for (std::size_t i = 0; i < 3 * n; ++i) im.closed.sum[i] += b.sum[i], im.closed.sum_sq[i] += b.sum_sq[i];
        for (std::size_t i = 0; i < n; ++i) im.closed.hits[i] += b.hits[i];
    }
    im.samples += b.count;
    im.rays += b.rays;
}

int PathTracer::samples() const { return m_impl->samples; }
std::uint64_t PathTracer::rays() const { return m_impl->rays; }
double PathTracer::build_seconds() const { return m_impl->build_seconds; }

Film PathTracer::film() const {
    const Impl& im = *m_impl;
    Film f(im.opt.width, im.opt.height);
    f.alpha.assign(f.pixels.size(), 0.0f);
    if (im.samples == 0) return f;
    const double inv = 1.0 / im.samples;
    const auto sum = [&](std::size_t i) { return im.closed.sum[i] + im.open.sum[i]; };
    for (std::size_t i = 0; i < f.pixels.size(); ++i) {
        f.pixels[i] = {static_cast<float>(sum(3 * i) * inv), static_cast<float>(sum(3 * i + 1) * inv),
                       static_cast<float>(sum(3 * i + 2) * inv)};
        f.alpha[i] = static_cast<float>((im.closed.hits[i] + im.open.hits[i]) * inv);
    }
    return f;
}

ValueImage PathTracer::variance() const {
    const Impl& im = *m_impl;
    ValueImage f(im.opt.width, im.opt.height, {"r", "g", "b"});
    const double n = im.samples;
    if (n < 2) return f;
    for (std::size_t i = 0; i < f.pixel_count(); ++i)
        for (int ch = 0; ch < 3; ++ch) {
            const std::size_t j = 3 * i + ch;
            const double mean = (im.closed.sum[j] + im.open.sum[j]) / n;
            const double sq = im.closed.sum_sq[j] + im.open.sum_sq[j];
            const double sample_var = std::max(0.0, (sq - n * mean * mean) / (n - 1));
            f.values[j] = static_cast<float>(sample_var / n);
        }
    return f;
}

Film render_path(const Scene& scene, const RenderOptions& options, const ProgressFn& progress, std::uint64_t* rays) {
    PathTracer pt(scene, options);
    if (options.time_limit > 0) {
        const auto t0 = std::chrono::steady_clock::now();
        while (pt.samples() < options.spp) {
            pt.render_pass(1);
            const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (progress) progress(std::min(1.0f, static_cast<float>(t / options.time_limit)));
            if (t >= options.time_limit) break;
        }
    } else {
        pt.render_pass(options.spp, progress);
    }
    if (rays) *rays = pt.rays();
    return pt.film();
}

namespace {
// Whether the scene has an ambient term, global or per light.
bool has_ambient(const Scene& scene) {
    bool ambient = max_component(scene.ambient) > 0;
    for (const Light& l : scene.lights) ambient |= max_component(light_color(l).ambient) > 0;
    return ambient;
}
// Which materials some object uses.
std::vector<bool> used_materials(const Scene& scene) {
    std::vector<bool> used(scene.materials.size(), false);
    for (const Object& o : scene.objects) used[o.material] = true;
    return used;
}
} // namespace

std::vector<std::string> path_notes(const Scene& scene) {
    std::vector<std::string> notes;
    if (has_ambient(scene))
        notes.push_back("the path tracer computes indirect light; the scene's ambient terms (global and per-light "
                        "ambient), which stand in for it, are not used");
    const std::vector<bool> used = used_materials(scene);
    std::string plain;
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        if (!used[i]) continue;
        const Material& m = scene.materials[i];
        const float s = Bsdf::energy_scale(m);
        if (s < 1) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.3g", static_cast<double>(s));
            notes.push_back("material '" + m.name +
                            "' would reflect more light than it receives (diffuse + specular + mirror/refraction "
                            "weights > 1); its diffuse and specular lobes are scaled by " +
                            buf);
        }
        const bool classic_spec = (m.model == ReflectionModel::phong || m.model == ReflectionModel::blinn_phong) &&
                                  max_component(m.specular) > 0;
        if (classic_spec && !m.normalized) plain += (plain.empty() ? "'" : ", '") + m.name + "'";
    }
    if (!plain.empty())
        notes.push_back("the path tracer uses the energy-normalised specular lobe for " + plain +
                        " (\"normalized\": true makes the rasterizer and the Whitted tracer use it too)");
    return notes;
}

std::vector<std::string> scene_warnings(const Scene& scene, const RenderOptions& options) {
    std::vector<std::string> out;
    const bool path = options.renderer == Renderer::path;
    const bool ambient = has_ambient(scene);
    // The path tracer always lights with the environment; the others unless it only reflects.
    const bool env = path ? has_environment(scene.environment) : lights_surfaces(scene.environment);
    const std::vector<bool> used = used_materials(scene);
    std::string emissive;
    for (std::size_t i = 0; i < scene.materials.size(); ++i)
        if (used[i] && max_component(scene.materials[i].emission) > 0)
            emissive += (emissive.empty() ? "'" : ", '") + scene.materials[i].name + "'";
    if (scene.lights.empty() && !env && (!ambient || path) && emissive.empty()) {
        out.push_back(path ? "nothing lights the scene (no lights, emissive materials or environment): the picture is "
                             "black; add a light or an \"environment\""
                           : "nothing lights the scene (no lights, ambient or environment): the picture is black; add "
                             "a light, an \"ambient\" colour or an \"environment\"");
    } else if (!path && !emissive.empty()) {
        const bool many = emissive.find(',') != std::string::npos;
        out.push_back(std::string(many ? "emissive materials " : "emissive material ") + emissive +
                      (many ? " glow but light" : " glows but lights") + " nothing else in the " +
                      (options.renderer == Renderer::raster ? "rasterizer" : "Whitted tracer") +
                      (scene.lights.empty() && !env && !ambient ? ", and nothing else lights the scene" : "") +
                      "; --renderer path lights with emission");
    }
    return out;
}

} // namespace shade
