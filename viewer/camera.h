// The viewer's camera moves (orbit, pan, zoom, fly, frame) and its light handles: points dragged
// across the picture, parallel to the image plane. Plain functions of shade::Camera, so the mouse,
// the keys and scripts move the camera the same way.
#pragma once

#include <optional>

#include "shade/scene.h"

namespace shade::view {

/// The camera's unit axes (forward to look_at, right, up in the picture) and its distance to look_at.
struct CameraFrame {
    Vec3 forward, right, up;
    float distance;
};
CameraFrame frame_of(const Camera& c);

/// Turns the camera about look_at: `yaw` about its up vector, then `pitch` about its right axis
/// (radians), stopping a degree short of the poles. The distance to look_at is kept.
Camera orbit(Camera c, float yaw, float pitch);
/// Moves position and look_at sideways so that the scene at look_at's depth follows a drag of
/// (dx, dy) pixels (y down) in a picture `height` pixels tall.
Camera pan(Camera c, float dx, float dy, int height);
/// Towards look_at by 0.85^steps of the distance (orthographic: the view height as well).
Camera zoom(Camera c, float steps);
/// Keeps the viewing direction and fits `b` in the view.
Camera fit(Camera c, const Bounds3& b);

/// Where world point `p` lands in a width x height picture, in pixels (y down); nothing when it
/// is behind the camera.
std::optional<Vec2> project(const Camera& c, Vec3 p, int width, int height, const Bounds3& scene_bounds);
/// `p` moved parallel to the image plane so that its picture moves by (dx, dy) pixels.
Vec3 drag_point(const Camera& c, Vec3 p, float dx, float dy, int height);

} // namespace shade::view
