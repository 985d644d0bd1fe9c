// The direction of a pinhole camera's ray through an image position (camera_ray in scene.cpp),
// written once over lanes: float for one ray, simd::f32x8 for eight (the Whitted tracer's blocks
// of camera rays), so both give the same bits. Internal to the library.
#pragma once

#include "math/fast_math.h"
#include "shade/scene.h"

namespace shade::detail {

/// The unit direction (dx, dy, dz) of the perspective camera ray through image position (x, y)
/// in pixels of a width x height image (camera_ray without a lens): the image position
/// unprojected onto the far plane (NDC z = 1), into the world, normalised.
template <class F>
[[gnu::always_inline]] inline void pinhole_direction(const CameraMatrices& cm, F x, F y, int width, int height, F& dx,
                                                     F& dy, F& dz) {
    const F nx = 2.0f * x / static_cast<float>(width) - 1.0f, ny = 1.0f - 2.0f * y / static_cast<float>(height);
    // transform_point(camera_from_clip, {nx, ny, 1}) and transform_vector(world_from_camera, .)
    const auto& a = cm.camera_from_clip.m;
    F c[3];
    for (int i = 0; i < 3; ++i) c[i] = a[i][0] * nx + a[i][1] * ny + a[i][2] * 1.0f + a[i][3];
    const F w = a[3][0] * nx + a[3][1] * ny + a[3][2] * 1.0f + a[3][3];
    const F inv_w = 1.0f / w;
    for (F& v : c) v = fast::select(w == 1.0f, v, v * inv_w);
    const auto& b = cm.world_from_camera.m;
    F d[3];
    for (int i = 0; i < 3; ++i) d[i] = b[i][0] * c[0] + b[i][1] * c[1] + b[i][2] * c[2];
    // normalize: a zero vector stays zero
    const F len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const auto ok = len2 > 0.0f;
    const F inv = 1.0f / simd::sqrt_exact(fast::select(ok, len2, F{} + 1.0f));
    dx = fast::select(ok, d[0] * inv, F{});
    dy = fast::select(ok, d[1] * inv, F{});
    dz = fast::select(ok, d[2] * inv, F{});
}

} // namespace shade::detail
