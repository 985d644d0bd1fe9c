// The Whitted integrator (Whitted 1980, "An improved illumination model for shaded display";
// docs/raytracer.md): the lecture's local model with shadow rays at each hit, plus perfect
// mirror reflection and Snell refraction weighted by the material's Fresnel mode, Beer-Lambert
// absorption inside dielectrics and environment light for escaping rays. Internal to trace/:
// render_trace and the shadowed debug views use it.
#pragma once

#include <vector>

#include "lights.h"
#include "sampling.h"
#include "shading/lighting_kernel.h"
#include "surface.h"

namespace shade::detail {

class WhittedIntegrator {
  public:
    WhittedIntegrator(const Scene& scene, const TraceScene& accel, const RenderOptions& opt)
        : m_scene(scene), m_accel(accel), m_opt(opt), m_footprint(scene.camera, opt.height, opt.spp),
          m_env_light(lights_surfaces(scene.environment)) {
        if (m_env_light) m_env = EnvironmentLight(scene.environment);
        // The packets' lights take the SIMD kernels (lighting_kernel.h) with fast math, point-like
        // lights only (a spherical light's samples draw random numbers lane by lane).
        m_batch_lights = opt.math == MathMode::fast && scene.lights.size() <= kMaxBatchLights;
        m_draws = m_env_light;
        for (const Light& l : scene.lights) {
            m_light_params.push_back(kernel::light_params(l));
            if (light_radius(l) > 0) m_batch_lights = false, m_draws = true;
        }
    }

    /// Whether the local model draws random numbers (samples of spherical lights or of the
    /// environment); when not, and the camera draws none, a sample's Rng is never read.
    bool draws_random_numbers() const { return m_draws; }

    /// Radiance arriving along `ray` (towards its origin), `depth` bounces after the primary
    /// hit. `hit_geometry`, when given, tells whether the ray hit anything (the film's coverage).
    /// `travelled` is the path's length before this ray (for texture mip levels).
    Rgb radiance(const Ray& ray, int depth, Rgb weight, Rng& rng, std::uint64_t& rays, bool* hit_geometry = nullptr,
                 float travelled = 0) const;

    /// The same for a batch of N rays (1, or TraceScene::kPacket for Embree ray packets), the
    /// lanes set in `active`: each lane's result, random numbers and ray count are those of
    /// `radiance` on that lane alone (up to float rounding in the packet traversal). Every array
    /// has N elements; `out` and `hit_geometry` are written in the active lanes.
    template <int N>
    void radiance(const Ray* ray, unsigned active, int depth, const Rgb* weight, Rng* rng, std::uint64_t& rays,
                  Rgb* out, bool* hit_geometry, const float* travelled) const;

    /// The local model at a hit, with shadow rays: emission (front side), ambient, diffuse,
    /// specular; the environment's light (Environment::illuminate) by `light_samples` shadow rays
    /// importance-sampled towards it.
    ShadingTerms local(const SurfaceHit& h, const SurfacePoint& sp, Rng& rng, std::uint64_t& rays) const;

    /// The same for the lanes of a batch of N hits set in `active`, the shadow rays of all the
    /// lanes towards one light (or one light sample) cast together.
    template <int N>
    void local(const SurfaceHit* const* h, const SurfacePoint* sp, unsigned active, Rng* rng, std::uint64_t& rays,
               ShadingTerms* terms) const;

    float footprint(float distance) const { return m_footprint.side(distance); }

  private:
    static constexpr std::size_t kMaxBatchLights = 8;
    template <int N> void occluded(const Ray* ray, const float* t_max, unsigned active, bool* blocked) const;

    const Scene& m_scene;
    const TraceScene& m_accel;
    const RenderOptions& m_opt;
    Footprint m_footprint;
    bool m_env_light;
    EnvironmentLight m_env;                          // the path tracer's environment sampling, when m_env_light
    std::vector<kernel::LightParams> m_light_params; // scene.lights flattened once
    bool m_batch_lights = false;                     // packets light their hits with the SIMD kernels
    bool m_draws = false;                            // draws_random_numbers()
    // local<kPacket>'s lights when m_batch_lights: each lane's ambient, diffuse and specular
    // terms as the scalar light loop gives them (up to float rounding), `origin` its shadow rays'.
    void batch_lights(const SurfaceHit* const* h, const SurfacePoint* sp, unsigned active, const Vec3* origin,
                      std::uint64_t& rays, ShadingTerms* t) const;
};

/// The Whitted frame over `accel`: with `packets`, blocks of 4x4 pixels traced as Embree ray
/// packets (TraceScene::kPacket lanes: camera, shadow and, while enough lanes follow, mirror and
/// refraction rays); without, one ray at a time. Both give the same picture up to float rounding.
Film render_whitted(const TraceScene& accel, const Scene& scene, const RenderOptions& opt, const ProgressFn& progress,
                    TraceStats* stats, bool packets);

} // namespace shade::detail
