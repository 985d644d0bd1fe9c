// The path tracer (docs/pathtracer.md): an unbiased Monte Carlo estimator of the rendering
// equation over the same scenes, shading core and sensor as the rasterizer and the Whitted
// tracer. Next-event estimation (one delta light and one emitter per vertex) with multiple
// importance sampling, emissive
// surfaces and the environment as lights, Russian roulette, a scrambled Sobol sequence per pixel.
// It renders in passes that a caller can stop, inspect and continue: the film after any pass is
// the mean of the samples so far, and it does not depend on the thread count or on how the
// samples were split into passes. The sums are kept in fixed blocks of kBlockSamples samples
// (docs/distributed.md), so blocks rendered elsewhere (other MPI ranks) and added in block order
// give the very same film, bit for bit.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shade/image.h"
#include "shade/options.h"
#include "shade/scene.h"

namespace shade {

/// The per-pixel sums of one block of samples [first, first + count), each started from zero:
/// radiance and its square (3 channels per pixel, row-major) and the camera rays that hit.
struct BlockSums {
    int first = 0, count = 0;
    std::vector<double> sum, sum_sq, hits;
    std::uint64_t rays = 0; ///< rays cast for this block
};

/// A progressive path tracer over one scene. The scene must outlive it and must not change.
class PathTracer {
  public:
    /// Builds the acceleration structure and the light distributions (options.width, height,
    /// max_depth, seed, path_sampling, russian_roulette, threads are read here and kept).
    PathTracer(const Scene& scene, const RenderOptions& options);
    ~PathTracer();
    PathTracer(const PathTracer&) = delete;
    PathTracer& operator=(const PathTracer&) = delete;

    /// Adds samples [samples(), samples() + count) to every pixel, in sample order, so any
    /// split into passes gives the same film. `progress` gets the fraction of this pass done.
    /// When `cancel` becomes true the pass is abandoned and the film stays as it was before it.
    /// Returns whether the pass completed.
    bool render_pass(int count, const ProgressFn& progress = {}, const std::atomic<bool>* cancel = nullptr);

    /// Samples per block. Every pixel sums the samples of block k = [k B, (k + 1) B) from zero
    /// and adds that sum to its running total in block order; a block not yet complete is kept
    /// apart and added to the total only in film() and variance(). Hence any split into passes,
    /// and any split of the blocks over processes, adds the same numbers in the same order.
    static constexpr int kBlockSamples = 16;

    /// The sums of samples [k B, k B + count) (0 < count <= B), computed from scratch without
    /// changing this tracer. Thread-safe with other render_block calls.
    BlockSums render_block(int k, int count = kBlockSamples) const;
    /// Adds a block computed by render_block (here or in another process with the same scene and
    /// options). Its first sample must be samples(), and samples() a multiple of B (a partial
    /// block can only be the last one added); throws std::invalid_argument otherwise.
    void add_block(const BlockSums& block);

    /// Samples per pixel accumulated so far.
    int samples() const;
    /// Rays cast so far (camera, bounce and shadow rays).
    std::uint64_t rays() const;
    /// Seconds spent building the BVH and the light distributions.
    double build_seconds() const;

    /// The mean radiance per pixel (alpha: coverage); an all-zero film before the first pass.
    Film film() const;
    /// The variance of that mean per pixel and channel (sample variance / samples; channels "r",
    /// "g", "b", every pixel counted as covered); zero with fewer than two samples. Plain values,
    /// not radiance: a ValueImage.
    ValueImage variance() const;

    struct Impl;

  private:
    std::unique_ptr<Impl> m_impl;
};

/// Render `options.spp` samples per pixel (or as many passes as `options.time_limit` allows)
/// in one call; `rays` receives the rays cast.
Film render_path(const Scene& scene, const RenderOptions& options, const ProgressFn& progress = {},
                 std::uint64_t* rays = nullptr);

/// What a user should know before path tracing `scene`: terms it does not use (global and
/// per-light ambient light), materials scaled down because they would reflect more than they
/// receive, and so on. One line each, without a prefix.
std::vector<std::string> path_notes(const Scene& scene);

/// What makes a picture dark for a reason the user should hear, for any renderer: nothing lights
/// the scene (no lights, ambient light, lighting environment or, for the path tracer, emission),
/// or emissive materials in a renderer that does not use emission as light (the rasterizer, the
/// Whitted tracer). One line each, without a prefix, saying what to do; empty when all is well.
std::vector<std::string> scene_warnings(const Scene& scene, const RenderOptions& options);

} // namespace shade
