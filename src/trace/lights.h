// The lights a path tracer samples (docs/theory.md#light-sampling), built once from a Scene: the
// lecture's delta lights, every emissive triangle and sphere and the environment (one of them
// chosen by power per vertex), with the densities that multiple importance sampling needs when
// a BSDF ray finds an emitter. Internal to trace/.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "shade/light_sampling.h"
#include "shade/scene.h"

namespace shade::detail {

/// The environment as a light: an image importance-sampled by luminance x sin(theta) on its
/// equirectangular grid, a uniform colour by uniform directions.
class EnvironmentLight {
  public:
    EnvironmentLight() = default;
    explicit EnvironmentLight(const Environment& env);
    /// A direction towards the environment and its solid-angle density.
    Vec3 sample(Vec2 u, float& pdf) const;
    /// The density of `sample` for direction d.
    float pdf(Vec3 d) const;
    /// The radiance it sends along -d (seen looking along d).
    Rgb radiance(Vec3 d) const { return environment_radiance(*m_env, d); }

  private:
    const Environment* m_env = nullptr;
    Distribution2D m_distribution; // empty for a uniform colour
};

/// Every light of a scene, for next-event estimation.
class LightSet {
  public:
    LightSet(const Scene& scene);

    /// The lecture's lights (delta: no BSDF sample can hit them).
    std::span<const Light> delta_lights() const { return m_scene.lights; }
    /// Whether there are emitters or an environment to choose from.
    bool has_emitters() const { return !m_choice.empty(); }

    /// One emitter or the environment, chosen by power, sampled from `p`. The radiance is the
    /// emission at the sampled point (front side only unless two-sided); pdf includes the
    /// probability of the choice. Nothing when the sample has no density.
    std::optional<LightSample> sample(Vec3 p, float u_choose, Vec2 u) const;

    /// The density with which `sample` from `p` picks point `x` on primitive `primitive` of
    /// object `object` (0 if that surface emits nothing).
    float pdf_emitter(std::uint32_t object, std::uint32_t primitive, Vec3 p, Vec3 x) const;
    /// The density with which `sample` picks direction d towards the environment.
    float pdf_environment(Vec3 d) const;

    /// The alpha of `object`'s material at barycentrics `b` of triangle `primitive`.
    float alpha_at(std::uint32_t object, std::uint32_t primitive, Vec2 b) const;
    /// The emission of `object` at barycentrics `b` of triangle `primitive` (textured emission,
    /// finest mip level).
    Rgb emission(std::uint32_t object, std::uint32_t primitive, Vec2 b) const;

  private:
    struct Emitter {
        std::uint32_t object, primitive;
        std::int32_t triangle = -1, sphere = -1; // index into m_triangles / m_spheres
    };
    const Scene& m_scene;
    std::vector<EmissiveTriangle> m_triangles;
    std::vector<std::array<Vec3, 3>> m_vertex_normals; // per triangle, world space (zero without normals)
    std::vector<EmissiveSphere> m_spheres;
    std::vector<Emitter> m_emitters;   // environment: the choice after the last emitter
    std::vector<std::int64_t> m_first; // per object: its first emitter, or -1
    bool m_environment = false;
    EnvironmentLight m_env;
    Distribution1D m_choice;
};

} // namespace shade::detail
