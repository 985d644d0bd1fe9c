// The viewer's camera moves and light handles (see camera.h).
#include "camera.h"

#include <algorithm>
#include <cmath>

namespace shade::view {

namespace {
// Rotates `v` about unit axis `a` by `angle` radians (Rodrigues' formula).
Vec3 rotate(Vec3 v, Vec3 a, float angle) {
    const float c = std::cos(angle), s = std::sin(angle);
    return v * c + cross(a, v) * s + a * dot(a, v) * (1 - c);
}
// World units per pixel at distance `depth` along the viewing axis.
float per_pixel(const Camera& c, float depth, int height) {
    return c.type == Camera::Type::perspective ? 2 * depth * std::tan(c.fov / 2) / static_cast<float>(height)
                                               : c.height / static_cast<float>(height);
}
} // namespace

CameraFrame frame_of(const Camera& c) {
    const Vec3 offset = c.look_at - c.position;
    CameraFrame f;
    f.distance = length(offset);
    f.forward = offset / f.distance;
    f.right = normalize(cross(f.forward, c.up));
    f.up = cross(f.right, f.forward);
    return f;
}

Camera orbit(Camera c, float yaw, float pitch) {
    const Vec3 up = normalize(c.up);
    Vec3 offset = rotate(c.position - c.look_at, up, -yaw);
    const float angle = std::acos(std::clamp(dot(normalize(offset), up), -1.0f, 1.0f)); // from up
    const float p = std::clamp(pitch, angle - radians(179), angle - radians(1));
    const Vec3 right = normalize(cross(up, offset));
    offset = rotate(offset, right, -p);
    c.position = c.look_at + offset;
    return c;
}

Camera pan(Camera c, float dx, float dy, int height) {
    const CameraFrame f = frame_of(c);
    const Vec3 move = (f.right * -dx + f.up * dy) * per_pixel(c, f.distance, height);
    c.position = c.position + move;
    c.look_at = c.look_at + move;
    return c;
}

Camera zoom(Camera c, float steps) {
    const float k = std::pow(0.85f, steps);
    c.position = c.look_at + (c.position - c.look_at) * k;
    if (c.type == Camera::Type::orthographic) c.height *= k;
    return c;
}

Camera fit(Camera c, const Bounds3& b) {
    const Vec3 forward = frame_of(c).forward;
    const float radius = std::max(length(b.hi - b.lo) * 0.5f, 1e-4f);
    const float distance = c.type == Camera::Type::perspective ? radius / std::sin(c.fov / 2) * 1.05f : 2 * radius;
    c.look_at = b.center();
    c.position = c.look_at - forward * distance;
    if (c.type == Camera::Type::orthographic) c.height = 2.1f * radius;
    return c;
}

std::optional<Vec2> project(const Camera& c, Vec3 p, int width, int height, const Bounds3& scene_bounds) {
    const CameraMatrices m = camera_matrices(c, static_cast<float>(width) / static_cast<float>(height), scene_bounds);
    const Vec4 q = transform_homogeneous(m.clip_from_world, p);
    if (!(q.w > 0)) return std::nullopt;
    return Vec2{(q.x / q.w + 1) * 0.5f * static_cast<float>(width),
                (1 - q.y / q.w) * 0.5f * static_cast<float>(height)};
}

Vec3 drag_point(const Camera& c, Vec3 p, float dx, float dy, int height) {
    const CameraFrame f = frame_of(c);
    const float depth = dot(p - c.position, f.forward);
    return p + (f.right * dx - f.up * dy) * per_pixel(c, depth, height);
}

} // namespace shade::view
