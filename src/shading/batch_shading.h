// The local reflection model for eight points at a time (structure of arrays, compiler vectors):
// the rasterizer's per-pixel shading of covered samples and its per-vertex (Gouraud) shading
// hand the kernel eight points of one material at a time, one array per coordinate. The
// equations are those of the scalar path (lighting_kernel.h, shared), with MathMode::fast.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shading/lighting_kernel.h"

namespace shade {

/// Eight points to shade, one array of eight per coordinate, and where their radiance goes.
struct ShadeLanes {
    const float *px, *py, *pz; ///< world positions
    const float *nx, *ny, *nz; ///< shading normals, any non-zero length (normalised here)
    const std::int32_t* back;  ///< non-zero: seen from behind (the emission leaves the front only)
    float *r, *g, *b;          ///< out: the surface colour (linear radiance)
};

/// Storage for one batch: the arrays a ShadeLanes points into.
struct ShadeBatch {
    static constexpr int kSize = simd::kLanes;
    alignas(32) float px[kSize], py[kSize], pz[kSize];
    alignas(32) float nx[kSize], ny[kSize], nz[kSize];
    alignas(32) std::int32_t back[kSize];
    alignas(32) float r[kSize], g[kSize], b[kSize];
    ShadeLanes lanes() { return {px, py, pz, nx, ny, nz, back, r, g, b}; }
};

/// Where the viewer is: the direction towards it at a point p is eye - p for a perspective
/// camera, `to_viewer` everywhere for an orthographic one (normalised by the kernel).
struct Viewer {
    bool perspective = true;
    Vec3 eye{0, 0, 0}, to_viewer{0, 0, 1};
};

/// The lighting of one frame (global ambient, lights flattened once, the equation, the viewer)
/// and the scene's materials with their constants for each light, applied to batches.
class BatchShader {
  public:
    BatchShader() = default;
    BatchShader(const LightingEnvironment& env, const Viewer& viewer, std::span<const Material> materials) {
        reset(env, viewer, materials);
    }
    /// Takes the lighting of `env` and forms each material's constants for every light (keeping
    /// the buffers: no allocation for as many lights and materials as before). `materials` must
    /// outlive the shader's use.
    void reset(const LightingEnvironment& env, const Viewer& viewer, std::span<const Material> materials);
    /// Whether shade() computes `m` as shade_terms does: the lambert, Phong and Blinn-Phong models
    /// without textures and without the Fresnel-weighted highlight. Everything else takes the
    /// scalar path.
    static bool accepts(const Material& m);
    /// Whether a lane's `back` flag changes what shade() gives for `m`: the material emits (any
    /// non-zero component), from its front only.
    static bool emission_depends_on_side(const Material& m) { return !m.two_sided_emission && m.emission != Rgb{}; }
    /// For all eight lanes of `count` consecutive vectors (vector j at lanes' pointers + 8 j):
    /// shade_terms(m, p, normalize(n), normalize(v), env).total() with MathMode::fast, `m` the
    /// material of index `material` (which must be accepted) and v towards the viewer, the
    /// emission only where not `back` or where the material emits from both sides. Lanes the
    /// caller does not use may hold anything (their outputs are then unspecified, but written).
    void shade(std::uint32_t material, const ShadeLanes& lanes, std::size_t count = 1) const;

  private:
    std::span<const Material> m_materials;
    std::vector<kernel::LightParams> m_lights;
    std::vector<kernel::LightTerms> m_terms; // material-major: m_terms[material * lights + light]
    std::vector<Rgb> m_ambient;              // per material: k_a La, the global ambient term
    LightingEquation m_equation = LightingEquation::lecture;
    Viewer m_viewer;
};

} // namespace shade
