// Rendering a Film with the renderer RenderOptions names, as every subcommand that renders does:
// the rasterizer, the Whitted tracer, or the path tracer in passes (progress, time limit,
// Ctrl-C) or over the ranks of an MPI job; and rank 0's gathering of a frame rendered in tiles.
#pragma once

#include <string>

#include "cli.h"
#include "shade/image.h"
#include "shade/options.h"
#include "shade/raster.h"
#include "shade/scene.h"

namespace shade::app {

/// Render with the chosen renderer; `work` describes what was done and how many samples, for the
/// summary. `variance` (path tracer only) receives the variance of the mean per pixel.
/// With `job`, the path tracer splits its samples over the ranks of an MPI job. With `raster`,
/// the rasterizer renders with that one and keeps its buffers (the caller frees them when it is
/// done, after writing the picture, instead of inside the frame's time).
shade::Film render_film(const shade::Scene& scene, const shade::RenderOptions& o, Progress& progress, std::string& work,
                        shade::ValueImage* variance = nullptr, bool job = false, shade::Rasterizer* raster = nullptr);

/// Rank 0 takes the other ranks' tiles of a frame rendered in parts (RenderOptions::tile_stride):
/// a value whose bits are not all zero (+0.0, what a rank holds where it did not render) comes
/// from the rank that rendered it, copied bit for bit (-0.0 included), so the picture is the
/// single process's.
void gather_tiles(shade::Film& film);

} // namespace shade::app
