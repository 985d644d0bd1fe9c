// The direction of a pinhole camera's ray through an image position (camera_ray in scene.cpp),
// written once over lanes: float for one ray, simd::f32x8 for eight (the Whitted tracer's blocks
// of camera rays), so both give the same bits. Internal to the library.
#pragma once

#include "math/lanes.h"
#include "shade/scene.h"

namespace shade::detail {

/// Normalised device coordinates (OpenGL: x right, y up, in [-1, 1]) of image position (x, y) in
/// pixels of a width x height image.
template <class F> [[gnu::always_inline]] inline void ndc(F x, F y, int width, int height, F& nx, F& ny) {
    nx = 2.0f * x / static_cast<float>(width) - 1.0f, ny = 1.0f - 2.0f * y / static_cast<float>(height);
}

/// The unit direction (dx, dy, dz) of the perspective camera ray through image position (x, y)
/// in pixels of a width x height image (camera_ray without a lens): the image position
/// unprojected onto the far plane (NDC z = 1), into the world, normalised.
template <class F>
[[gnu::always_inline]] inline void pinhole_direction(const CameraMatrices& cm, F x, F y, int width, int height, F& dx,
                                                     F& dy, F& dz) {
    F nx, ny;
    ndc(x, y, width, height, nx, ny);
    const kernel::V3<F> c = kernel::transform_point(cm.camera_from_clip, kernel::V3<F>{nx, ny, F{} + 1.0f});
    const kernel::V3<F> d = kernel::normalize(kernel::transform_vector(cm.world_from_camera, c));
    dx = d.x, dy = d.y, dz = d.z;
}

} // namespace shade::detail
