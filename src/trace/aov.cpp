// Debug views of the local model ("arbitrary output variables", docs/cli.md#debug-views): the
// terms of the lecture's equation at the first surface each camera ray hits, shadowed (with the
// Whitted tracer's shadow rays) or not (as the rasterizer sees them).
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "whitted.h"

namespace shade {

std::vector<std::string> aov_channels(Aov a) {
    switch (a) {
    case Aov::normal:
        return {"x", "y", "z"};
    case Aov::fresnel:
        return {"r", "g", "b"};
    default:
        return {std::string(kAovNames[static_cast<std::size_t>(a)])};
    }
}

DisplayImage aov_display_image(std::string_view name, const ValueImage& f) {
    const std::size_t n = f.pixel_count();
    const bool normal = name == "normal", depth = name == "depth";
    float lo = INFINITY, hi = -INFINITY;
    if (depth)
        for (std::size_t i = 0; i < n; ++i)
            if (f.covered(i) > 0) lo = std::min(lo, f.mean(i, 0)), hi = std::max(hi, f.mean(i, 0));
    DisplayImage out;
    out.width = f.width;
    out.height = f.height;
    out.values.resize(n * 3);
    const int nc = f.channel_count();
    for (std::size_t i = 0; i < n; ++i) {
        Rgb v{0, 0, 0};
        if (f.covered(i) > 0) {
            for (int c = 0; c < 3; ++c) v[c] = f.mean(i, nc == 1 ? 0 : c);
            if (normal) v = (v + Rgb{1, 1, 1}) * 0.5f;
            if (depth) v = Rgb{1, 1, 1} * (hi > lo ? (v.x - lo) / (hi - lo) : 0.0f);
        }
        for (int c = 0; c < 3; ++c) out.values[3 * i + c] = v[c] > 0 ? std::min(v[c], 1.0f) : 0.0f; // NaN: 0
    }
    return out;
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
            AovImage img{std::string(kAovNames[k]) + (per_light ? ".light" + std::to_string(l) : ""), Film{}};
            if (radiance) {
                Film f(width, height);
                f.alpha.assign(f.pixels.size(), 0.0f);
                img.image = std::move(f);
            } else {
                ValueImage v(width, height, aov_channels(a));
                v.coverage.assign(v.pixel_count(), 0.0f);
                img.image = std::move(v);
            }
            out.push_back(std::move(img));
        }
    }
    const CameraMatrices cam = camera_matrices(scene, width, height);
    const bool shadowed = opt.renderer == Renderer::trace;
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        const TraceScene accel(scene);
        const detail::WhittedIntegrator integrator(scene, accel, opt);
        const std::optional<EnvironmentLighting> env_lighting =
            lights_surfaces(scene.environment) ? std::optional<EnvironmentLighting>(scene.environment) : std::nullopt;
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
                    detail::SurfacePoint sp;
                    std::optional<Material> textured;
                    detail::surface_point(scene, *hit, ray.direction, 0, sp, textured);
                    const Material& m = sp.material();
                    const Vec3 n = sp.n, v = sp.v;
                    const bool front = sp.front;
                    const float w = 1.0f / static_cast<float>(opt.spp);
                    ShadingTerms terms{};
                    bool have_terms = false;
                    for (Aov a : aovs) {
                        const int base = first[static_cast<std::size_t>(a)];
                        auto add = [&](int i, Rgb c) {
                            if (Film* f = std::get_if<Film>(&out[i].image)) {
                                f->pixels[pixel] += c * w;
                                f->alpha[pixel] += w;
                            } else {
                                ValueImage& values = std::get<ValueImage>(out[i].image);
                                const int nc = values.channel_count();
                                for (int ch = 0; ch < nc; ++ch) values.values[pixel * nc + ch] += c[ch] * w;
                                values.coverage[pixel] += w;
                            }
                        };
                        if ((a == Aov::diffuse || a == Aov::specular || a == Aov::ambient || a == Aov::emission) &&
                            !have_terms) {
                            if (shadowed) {
                                terms = integrator.local(*hit, sp, rng, rays);
                            } else {
                                // The rasterizer's terms: its prefiltered environment light included.
                                terms =
                                    shade_terms(m, hit->p, n, v, {scene.ambient, scene.lights, opt.lighting, opt.math});
                                if (env_lighting) add_environment_light(terms, m, *env_lighting, n, v);
                            }
                            if (!detail::emission_visible(sp)) terms.emission = {0, 0, 0};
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
                                const LightIncidence inc = light_incidence(scene.lights[l], hit->p, opt.math);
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
