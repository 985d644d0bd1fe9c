// The software rasterizer: homogeneous clipping, a watertight fixed-point edge-function core
// with the top-left fill rule, a depth buffer, supersampling, and the three shading
// frequencies (flat, Gouraud, Phong) over any reflection model of the shading core.
// Multithreaded over screen tiles with oneTBB; the output does not depend on the thread count.
// docs/rasterizer.md describes the pipeline, the fill rule and the sample pattern.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "shade/image.h"
#include "shade/options.h"
#include "shade/scene.h"

namespace shade {

/// What a render did, for the CLI's summary and the benchmarks.
struct RasterStats {
    std::size_t triangles = 0;        ///< triangles submitted
    std::size_t raster_triangles = 0; ///< after culling and clipping, covering some sample
};

/// The rasterizer, as an object that keeps its buffers (vertices, set-up triangles, tile bins,
/// each thread's tile buffers and the film) from frame to frame: a frame like the previous one
/// allocates nothing. Its stages (docs/rasterizer.md): vertex, triangle setup and binning, and
/// per tile visibility, shading and resolve. One render at a time per object.
class Rasterizer {
public:
    Rasterizer();
    ~Rasterizer();
    Rasterizer(Rasterizer&&) noexcept;
    Rasterizer& operator=(Rasterizer&&) noexcept;

    /// Render `scene` into the object's film (valid until the next render) and return it; as
    /// render_raster.
    const Film& render(const Scene& scene, const RenderOptions& options, const ProgressFn& progress = {},
                       RasterStats* stats = nullptr);
    /// Move the film out (the next render allocates a new one).
    Film release_film();

    struct State;

private:
    std::unique_ptr<State> state_;
};

/// Render `scene` into a linear film of options.width x options.height. The scene must be valid
/// (`Scene::validate` empty). Pixels no triangle covers are black.
Film render_raster(const Scene& scene, const RenderOptions& options, const ProgressFn& progress = {},
                   RasterStats* stats = nullptr);

/// Sample positions inside a pixel, in [0,1)^2 from the pixel's top-left corner, as the
/// rasterizer uses them (rounded to 1/256 pixel): spp = 1 is the pixel centre, a square spp is
/// an ordered k x k grid of cell centres, any other spp is a stratified Hammersley set.
std::vector<Vec2> sample_pattern(int spp);

/// Test hook on the very same edge-function core the renderer uses: how many of `triangles`
/// (screen coordinates in pixels, y down, either winding) cover each sample of a
/// width x height x spp grid. Index: (y * width + x) * spp + sample.
std::vector<int> coverage_counts(std::span<const std::array<Vec2, 3>> triangles, int width, int height, int spp);

} // namespace shade
