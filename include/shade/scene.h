// The Scene: plain data that loaders build and renderers read. Built once, then read-only while
// rendering (safe to share across threads). Meshes are in object space; objects place them in
// the world with a transform and give them a material.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shade/error.h"
#include "shade/geometry.h"
#include "shade/shading.h"

namespace shade {

/// A pinhole (perspective) or orthographic camera. The camera looks from `position` towards
/// `look_at`; `up` fixes the roll.
struct Camera {
    enum class Type { perspective, orthographic };
    Type type = Type::perspective;
    Vec3 position{0, 0, 5};
    Vec3 look_at{0, 0, 0};
    Vec3 up{0, 1, 0};
    float fov = radians(45); ///< vertical field of view, radians, in (0, pi) (perspective)
    float height = 2;        ///< world-space height of the view (orthographic), > 0
    float near = 0;          ///< near plane distance; 0 = derived from the scene bounds
    float far = 0;           ///< far plane distance; 0 = derived from the scene bounds
    /// Thin lens (ray tracers; perspective only): the lens diameter in world units, >= 0; 0 is
    /// a pinhole. Points at `focus_distance` along the view axis are sharp.
    float aperture = 0;
    float focus_distance = 0; ///< > 0; 0 = the distance from position to look_at
};

/// One placed mesh.
struct Object {
    std::string name;
    std::uint32_t mesh = 0;     ///< index into Scene::meshes
    std::uint32_t material = 0; ///< index into Scene::materials
    Mat4 world_from_object;
    /// > 0: the mesh tessellates an exact sphere of this radius centred at the object's origin;
    /// the ray tracer intersects the exact sphere instead of the mesh.
    float sphere_radius = 0;
};

/// Everything a renderer needs.
struct Scene {
    Camera camera;
    Rgb ambient{0, 0, 0};    ///< global ambient light La
    Environment environment; ///< what escaping rays see; black by default
    std::vector<Light> lights;
    std::vector<Material> materials;
    std::vector<Mesh> meshes;
    std::vector<Object> objects;

    /// Total triangles over all objects.
    std::size_t triangle_count() const;
    /// World-space bounds of all objects.
    Bounds3 bounds() const;
    /// Problems a renderer would trip over (bad indices, NaN, degenerate camera...); empty when
    /// the scene is valid. Loaders call it; so should code that builds a Scene by hand.
    std::vector<Diagnostic> validate() const;
};

/// View and projection of a camera for an image of `aspect` = width / height; near and far
/// resolved from the scene bounds when the camera leaves them 0.
struct CameraMatrices {
    Mat4 world_from_camera;
    Mat4 camera_from_world;
    Mat4 clip_from_camera;
    Mat4 camera_from_clip;
    Mat4 clip_from_world;
    float near = 0, far = 0;
    Vec3 forward; ///< unit viewing direction in the world
};
CameraMatrices camera_matrices(const Camera& c, float aspect, const Bounds3& scene_bounds);
/// The same for the scene's camera and an image of width x height; the scene's bounds (a pass
/// over every vertex) are computed only when the camera leaves near or far to them.
CameraMatrices camera_matrices(const Scene& scene, int width, int height);

/// A ray: origin and unit direction.
struct Ray {
    Vec3 origin, direction;
};

/// The camera ray through image position (x, y) in pixels (y down, (0, 0) the top-left corner)
/// of a width x height image: exactly the line the rasterizer projects onto that position.
/// Perspective rays start at the eye, orthographic ones on the near plane. With an aperture,
/// `lens` in [0, 1)^2 picks the point on the lens (uniform over the disc, concentric map) and
/// the ray passes through the point of the pinhole ray at the focus distance (thin lens, PBR
/// 4th ed., 5.2.3); (0.5, 0.5) is the lens centre, the pinhole ray.
Ray camera_ray(const Camera& c, const CameraMatrices& m, float x, float y, int width, int height,
               Vec2 lens = {0.5f, 0.5f});

} // namespace shade
