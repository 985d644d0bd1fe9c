// RenderOptions: every setting of a render, shared by the library and the CLI. A scene file's
// `image` and `render` blocks fill it, then the CLI's flags override what they name.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "shade/image.h"
#include "shade/shading.h"

namespace shade {

/// Where the local reflection model is evaluated (lecture, "Shading Algorithms").
enum class ShadingFrequency {
    flat,    ///< once per triangle (face normal at the centroid)
    gouraud, ///< at the vertices, colours interpolated
    phong,   ///< normals and positions interpolated, lighting per pixel
};
inline constexpr std::string_view kShadingNames[] = {"flat", "gouraud", "phong"};
inline constexpr std::string_view kLightingNames[] = {"lecture", "opengl"};

/// Which renderer makes the picture.
enum class Renderer {
    raster, ///< the software rasterizer (local shading, environment-map reflection)
    trace,  ///< the Whitted ray tracer (shadows, mirror reflection, refraction)
    path,   ///< the path tracer: direct and indirect light (docs/pathtracer.md)
};
inline constexpr std::string_view kRendererNames[] = {"raster", "trace", "path"};

/// The most samples per pixel a renderer takes: the rasterizer's and the Whitted tracer's
/// sample patterns stop at 256; the progressive path tracer goes to 2^20.
constexpr int max_spp(Renderer r) { return r == Renderer::path ? 1048576 : 256; }

/// The bounces after the primary hit a renderer gets when neither the scene file nor a flag
/// chooses: 16 for the path tracer (indirect light needs them), 5 for the Whitted tracer.
constexpr int default_max_depth(Renderer r) { return r == Renderer::path ? 16 : 5; }

/// RenderOptions::spp and max_depth handed to the scene reader as "not chosen yet", so that once
/// the file and the flags have been applied, settle_options can tell what they chose.
inline constexpr int kUnsetOption = -1;

/// Which estimators the path tracer combines for light that reaches a surface from emitters and
/// the environment (docs/theory.md#the-estimator). Delta lights (point, spot, directional) are always
/// sampled: no BSDF sample can hit them.
enum class PathSampling {
    mis,   ///< light and BSDF samples weighted by the power heuristic (Veach 1997)
    light, ///< light samples only (emission found by a BSDF ray is not counted, except by the camera)
    bsdf,  ///< BSDF samples only (no shadow rays towards area lights or the environment)
};
inline constexpr std::string_view kPathSamplingNames[] = {"mis", "light", "bsdf"};

/// Which faces the rasterizer discards.
enum class CullMode { none, back };
inline constexpr std::string_view kCullNames[] = {"none", "back"};

/// All settings of one render. Defaults are documented in docs/scene-format.md#render.
struct RenderOptions {
    int width = 800;  ///< pixels, 1..16384
    int height = 600; ///< pixels, 1..16384
    ShadingFrequency shading = ShadingFrequency::phong;
    LightingEquation lighting = LightingEquation::lecture;
    /// Fast (shade's polynomials, documented error bounds) or exact (C library) pow in the
    /// lighting equations (docs/theory.md#fast-math).
    MathMode math = MathMode::fast;
    int spp = 1;     ///< samples per pixel: 1..256 (raster, trace), 1..1048576 (path)
    int threads = 0; ///< worker threads; 0 = all hardware threads
    CullMode cull = CullMode::none;
    bool two_sided = true; ///< back faces are lit with the flipped normal
    SensorSettings sensor; ///< exposure and tone mapping
    Renderer renderer = Renderer::raster;
    int max_depth = default_max_depth(Renderer::trace); ///< ray tracers: bounces after the primary hit, 0..1024
    int light_samples = 16;                             ///< ray tracer: shadow samples per spherical light, 1..4096
    std::uint32_t seed = 0;                             ///< ray tracers: random-number seed
    /// Path tracer: stop after the pass during which this many seconds of sampling have passed;
    /// 0 = no limit (then `spp` samples are taken). Finite, >= 0.
    double time_limit = 0;
    PathSampling path_sampling = PathSampling::mis; ///< path tracer: estimators for emitters
    bool russian_roulette = true;                   ///< path tracer: unbiased Russian roulette after 3 bounces
    /// Part of a frame (distributed rendering, docs/distributed.md): the rasterizer and the
    /// Whitted tracer render only their image tiles t with t % tile_stride == tile_offset and
    /// leave the other pixels 0 (alpha 0). Every pixel is computed the same way whichever part it
    /// is in, so the parts for offsets 0..stride-1 add up to the whole frame bit for bit.
    /// tile_stride >= 1, 0 <= tile_offset < tile_stride; the path tracer ignores them.
    int tile_stride = 1;
    int tile_offset = 0;
    /// Loading: model files may refer to files outside their folder (`--allow-outside-paths`;
    /// not settable from a scene file).
    bool allow_outside_paths = false;
    /// Loading: a model file rendered directly gets a Lambert ground plane just below it that
    /// catches its shadows (`--ground`; docs/cli.md#rendering-a-model-file). Scene files ignore it.
    bool ground = false;
    /// Loading: a model file rendered directly has +z up (Blender's OBJ export; `--up z`) and is
    /// turned so that its +z points along shade's +y, cameras and lights with it, before it is
    /// framed. Scene files ignore it (the CLI refuses `--up` for them).
    bool z_up = false;
    /// Loading: which camera a model file rendered directly is seen through (`--camera`):
    /// 0 = the file's first camera, or the framing one when it has none; N >= 1 = the file's N-th
    /// camera (an error when it has fewer); -1 = the framing one, ignoring the file's cameras.
    int model_camera = 0;
};

/// What depends on the renderer the scene file and the flags chose together, as every renderer's
/// caller (the CLI, the viewer) settles it: max_depth still kUnsetOption becomes
/// default_max_depth(renderer); spp still kUnsetOption becomes 1, or as many samples as the
/// renderer takes (max_spp) for the path tracer under a time limit. Returns what is wrong, without
/// a prefix ("512 samples per pixel is more than the raster renderer takes: at most 256 (...)"),
/// or "" when nothing is.
inline std::string settle_options(RenderOptions& o) {
    if (o.max_depth == kUnsetOption) o.max_depth = default_max_depth(o.renderer);
    const bool timed = o.renderer == Renderer::path && o.time_limit > 0;
    if (o.spp == kUnsetOption) o.spp = timed ? max_spp(o.renderer) : 1;
    if (o.spp <= max_spp(o.renderer)) return {};
    return std::to_string(o.spp) + " samples per pixel is more than the " +
           std::string(kRendererNames[static_cast<int>(o.renderer)]) + " renderer takes: at most " +
           std::to_string(max_spp(o.renderer)) + " (the path renderer takes up to " +
           std::to_string(max_spp(Renderer::path)) + ")";
}

/// Called by a renderer with the fraction done (0..1), from any thread, one call at a time.
using ProgressFn = std::function<void(float)>;

/// Index of `name` in `names`, or -1.
template <std::size_t N> int find_name(std::string_view name, const std::string_view (&names)[N]) {
    for (std::size_t i = 0; i < N; ++i)
        if (names[i] == name) return static_cast<int>(i);
    return -1;
}

} // namespace shade
