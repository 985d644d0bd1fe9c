// The local reflection model for eight points at a time (structure of arrays, compiler vectors):
// the rasterizer's per-pixel shading of covered samples and its per-vertex (Gouraud) shading
// batch the points whose material the kernel takes and call shade() once per eight. The
// equations are those of the scalar path (lighting_kernel.h, shared), with MathMode::fast.
#pragma once

#include <cstdint>
#include <vector>

#include "shading/lighting_kernel.h"

namespace shade {

/// Up to eight points to shade: inputs and the radiance that comes out, one array per coordinate.
struct ShadeBatch {
    static constexpr int kSize = simd::kLanes;
    alignas(32) float px[kSize], py[kSize], pz[kSize]; ///< world positions
    alignas(32) float nx[kSize], ny[kSize], nz[kSize]; ///< shading normals, any non-zero length (normalised here)
    alignas(32) float vx[kSize], vy[kSize], vz[kSize]; ///< towards the viewer, any non-zero length (normalised here)
    alignas(32) std::int32_t front[kSize];             ///< non-zero: seen from the front (the emission leaves)
    alignas(32) float r[kSize], g[kSize], b[kSize];    ///< out: the surface colour (linear radiance)
};

/// The lighting of one frame (global ambient, lights flattened once, the equation), applied to batches.
class BatchShader {
  public:
    BatchShader() = default;
    explicit BatchShader(const LightingEnvironment& env) { reset(env); }
    /// Takes the lighting of `env` (keeping its buffer: no allocation for as many lights as before).
    void reset(const LightingEnvironment& env);
    /// Whether shade() computes `m` as shade_terms does: the lambert, Phong and Blinn-Phong models
    /// without textures and without the Fresnel-weighted highlight. Everything else takes the
    /// scalar path.
    static bool accepts(const Material& m);
    /// For the lanes [0, count): shade_terms(m, p, normalize(n), normalize(v), env).total() with
    /// MathMode::fast, the emission only where `front` or the material emits from both sides.
    /// `m` must be accepted; the other lanes' outputs are unspecified.
    void shade(const Material& m, ShadeBatch& batch, int count) const;

  private:
    std::vector<kernel::LightParams> m_lights;
    Rgb m_ambient{0, 0, 0};
    LightingEquation m_equation = LightingEquation::lecture;
};

} // namespace shade
