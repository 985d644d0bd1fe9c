// Scene queries, validation and the camera's matrices.
#include "shade/scene.h"

#include "scene/camera_lanes.h"
#include "shade/sampling.h"

#include <cmath>
#include <string>

namespace shade {

std::size_t Scene::triangle_count() const {
    std::size_t n = 0;
    for (const Object& o : objects) n += meshes[o.mesh].triangle_count();
    return n;
}

Bounds3 Scene::bounds() const {
    Bounds3 b;
    for (const Object& o : objects)
        for (const Vec3& p : meshes[o.mesh].positions) b.extend(transform_point(o.world_from_object, p));
    return b;
}

namespace {
void check(std::vector<Diagnostic>& out, bool ok, std::string what) {
    if (!ok) out.push_back({"", 0, 0, std::move(what)});
}
} // namespace

std::vector<Diagnostic> Scene::validate() const {
    std::vector<Diagnostic> d;
    const Vec3 view = camera.look_at - camera.position;
    check(d, is_finite(camera.position) && is_finite(camera.look_at) && is_finite(camera.up),
          "camera: position, look_at and up must be finite");
    check(d, dot(view, view) > 0, "camera: look_at must differ from position");
    check(d, length(cross(normalize(view), normalize(camera.up))) > 1e-6f,
          "camera: up must not be parallel to the viewing direction");
    if (camera.type == Camera::Type::perspective)
        check(d, camera.fov > 0 && camera.fov < kPi, "camera: fov must be in (0, 180) degrees");
    else
        check(d, camera.height > 0 && std::isfinite(camera.height), "camera: height must be > 0");
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const Object& o = objects[i];
        const std::string name = "objects[" + std::to_string(i) + "]";
        check(d, o.mesh < meshes.size(), name + ": mesh index out of range");
        check(d, o.material < materials.size(), name + ": material index out of range");
        bool finite = true;
        for (const auto& row : o.world_from_object.m)
            for (float v : row) finite &= std::isfinite(v);
        check(d, finite, name + ": transform has a non-finite entry");
        check(d, std::abs(determinant(o.world_from_object)) > 0, name + ": transform is singular");
    }
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        const Mesh& m = meshes[i];
        const std::string name = "meshes[" + std::to_string(i) + "]";
        check(d, m.indices.size() % 3 == 0, name + ": index count is not a multiple of 3");
        check(d, m.normals.size() == m.positions.size(), name + ": needs one normal per position");
        check(d, m.uvs.empty() || m.uvs.size() == m.positions.size(), name + ": needs no or one uv per position");
        bool in_range = true, finite = true;
        for (auto idx : m.indices) in_range &= idx < m.positions.size();
        for (const Vec3& p : m.positions) finite &= is_finite(p);
        for (const Vec3& n : m.normals) finite &= is_finite(n);
        check(d, in_range, name + ": index out of range");
        check(d, finite, name + ": non-finite position or normal");
    }
    for (const Light& l : lights) {
        const LightColor& c = light_color(l);
        check(d, is_finite(c.ambient) && is_finite(c.diffuse) && is_finite(c.specular), "light: non-finite colour");
    }
    return d;
}

CameraMatrices camera_matrices(const Scene& scene, int width, int height) {
    const Camera& c = scene.camera;
    return camera_matrices(c, static_cast<float>(width) / static_cast<float>(height),
                           c.near > 0 && c.far > 0 ? Bounds3{} : scene.bounds());
}

CameraMatrices camera_matrices(const Camera& c, float aspect, const Bounds3& scene_bounds) {
    CameraMatrices r;
    r.world_from_camera = world_from_camera(c.position, c.look_at, c.up);
    r.camera_from_world = inverse(r.world_from_camera);
    r.forward = normalize(c.look_at - c.position);
    float near = c.near, far = c.far;
    if (near <= 0 || far <= 0) {
        // Depth range of the scene's bounding box along the view axis, with a margin.
        float lo = INFINITY, hi = -INFINITY;
        if (!scene_bounds.empty())
            for (int i = 0; i < 8; ++i) {
                const Vec3 p{(i & 1) ? scene_bounds.hi.x : scene_bounds.lo.x,
                             (i & 2) ? scene_bounds.hi.y : scene_bounds.lo.y,
                             (i & 4) ? scene_bounds.hi.z : scene_bounds.lo.z};
                const float depth = dot(p - c.position, r.forward);
                lo = std::min(lo, depth);
                hi = std::max(hi, depth);
            }
        if (!(hi > 0)) lo = 0.1f, hi = 100.0f;
        const float margin = 0.01f * (hi - lo) + 1e-3f;
        if (far <= 0) far = hi + margin;
        if (near <= 0) near = c.type == Camera::Type::perspective ? std::max(lo - margin, far * 1e-5f) : lo - margin;
    }
    r.near = near;
    r.far = far;
    r.clip_from_camera = c.type == Camera::Type::perspective ? perspective(c.fov, aspect, near, far)
                                                             : orthographic(c.height, aspect, near, far);
    r.camera_from_clip = inverse(r.clip_from_camera);
    r.clip_from_world = r.clip_from_camera * r.camera_from_world;
    return r;
}

Ray camera_ray(const Camera& c, const CameraMatrices& m, float x, float y, int width, int height, Vec2 lens) {
    Ray r;
    if (c.type == Camera::Type::perspective) {
        r.origin = c.position;
        detail::pinhole_direction(m, x, y, width, height, r.direction.x, r.direction.y, r.direction.z);
        if (c.aperture > 0) {
            // Thin lens: from a point on the lens through where the pinhole ray meets the plane
            // of focus (PBR 4th ed., 5.2.3).
            const float focus = c.focus_distance > 0 ? c.focus_distance : length(c.look_at - c.position);
            const Vec3 focal_point = r.origin + r.direction * (focus / dot(r.direction, m.forward));
            const Vec2 d = sample_disc_concentric(lens) * (c.aperture / 2);
            r.origin = transform_point(m.world_from_camera, {d.x, d.y, 0});
            r.direction = normalize(focal_point - r.origin);
        }
    } else {
        // The image position unprojected onto the near plane (OpenGL NDC z = -1).
        float nx, ny;
        detail::ndc(x, y, width, height, nx, ny);
        const Vec3 near_cam = transform_point(m.camera_from_clip, {nx, ny, -1});
        r.origin = transform_point(m.world_from_camera, near_cam);
        r.direction = m.forward;
    }
    return r;
}

} // namespace shade
