// The Whitted integrator (Whitted 1980, "An improved illumination model for shaded display";
// docs/raytracer.md): the lecture's local model with shadow rays at each hit, plus perfect
// mirror reflection and Snell refraction weighted by the material's Fresnel mode, Beer-Lambert
// absorption inside dielectrics and environment light for escaping rays. Internal to trace/:
// render_trace and the shadowed debug views use it.
#pragma once

#include "lights.h"
#include "sampling.h"
#include "surface.h"

namespace shade::detail {

class WhittedIntegrator {
  public:
    WhittedIntegrator(const Scene& scene, const TraceScene& accel, const RenderOptions& opt)
        : m_scene(scene), m_accel(accel), m_opt(opt), m_footprint(scene.camera, opt.height, opt.spp),
          m_env_light(lights_surfaces(scene.environment)) {
        if (m_env_light) m_env = EnvironmentLight(scene.environment);
    }

    /// Radiance arriving along `ray` (towards its origin), `depth` bounces after the primary
    /// hit. `hit_geometry`, when given, tells whether the ray hit anything (the film's coverage).
    /// `travelled` is the path's length before this ray (for texture mip levels).
    Rgb radiance(const Ray& ray, int depth, Rgb weight, Rng& rng, std::uint64_t& rays, bool* hit_geometry = nullptr,
                 float travelled = 0) const;

    /// The local model at a hit, with shadow rays: emission (front side), ambient, diffuse,
    /// specular; the environment's light (Environment::illuminate) by `light_samples` shadow rays
    /// importance-sampled towards it.
    ShadingTerms local(const SurfaceHit& h, const SurfacePoint& sp, Rng& rng, std::uint64_t& rays) const;

    float footprint(float distance) const { return m_footprint.side(distance); }

  private:
    const Scene& m_scene;
    const TraceScene& m_accel;
    const RenderOptions& m_opt;
    Footprint m_footprint;
    bool m_env_light;
    EnvironmentLight m_env; // the path tracer's environment sampling, when m_env_light
};

} // namespace shade::detail
