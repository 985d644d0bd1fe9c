// Geometry: indexed triangle meshes with per-vertex normals, normal generation, and the
// built-in shapes (sphere, plane, box and Newell's Bezier teapot). Every mesh that reaches a
// renderer has one normal per vertex; faces that must look faceted simply do not share vertices.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "shade/math.h"

namespace shade {

/// An indexed triangle mesh in object space. Triangles are counter-clockwise seen from the
/// front (as OpenGL and glTF); `normals` has one unit normal per position.
struct Mesh {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;
    std::vector<Vec2> uvs;      ///< texture coordinates, one per position, or empty; (0, 0) is the image's top-left
    std::vector<Vec4> tangents; ///< with uvs: unit tangent along +u (xyz) and bitangent sign (w), see build_mesh
    std::vector<std::uint32_t> indices; ///< 3 per triangle

    std::size_t triangle_count() const { return indices.size() / 3; }
    Bounds3 bounds() const;
};

/// A triangle soup "corner" before normals are known: a position index and, when the source
/// gave one, its normal.
struct MeshCorner {
    std::uint32_t position;
    std::optional<Vec3> normal;
    std::optional<Vec2> uv; ///< texture coordinates, when the source gave them
};

/// Builds a `Mesh` from positions and triangle corners (3 per triangle). Corners with a normal
/// keep it as given; corners without get an angle-weighted average of the face normals around
/// their position, taken only over faces within `crease_angle` radians of their own face, so a
/// box stays flat-faced and a sphere smooth (Thürmer & Wüthrich 1998, "Computing vertex
/// normals from polygonal facets"). Corners with equal position, normal and texture
/// coordinates share a vertex; the mesh has `uvs` when any corner has them, and then per-vertex
/// `tangents` for normal maps: the area-weighted sum of its triangles' dP/du, orthogonalised
/// against the normal, and the sign that turns cross(n, t) into texture "up" (Lengyel 2001).
/// Degenerate (zero-area) triangles are dropped. Precondition: indices are in range.
Mesh build_mesh(std::span<const Vec3> positions, const std::vector<MeshCorner>& corners, float crease_angle);

/// A triangle corner by index into separate attribute arrays, as OBJ stores them: `uv` and
/// `normal` are -1 where the source gave none.
struct IndexedCorner {
    std::uint32_t position;
    std::int32_t uv = -1, normal = -1;
    bool operator==(const IndexedCorner&) const = default;
};

/// The same mesh as `build_mesh` of the corners with these values (bit for bit, vertex order
/// included), built without hashing where a position has one normal and uv: corners are
/// matched against the first vertex made at their position, and only the others go through a
/// hash table. Corners without a normal take the value-based path. Precondition: indices are
/// in range.
Mesh build_mesh(std::span<const Vec3> positions, std::span<const Vec3> normals, std::span<const Vec2> uvs,
                std::span<const IndexedCorner> corners, float crease_angle);

/// Default crease angle for generated normals: 60 degrees (docs/scene-format.md).
inline constexpr float kDefaultCreaseAngle = radians(60.0f);

/// UV sphere of `radius` centred at the origin, `segments` around (>= 3) and segments / 2 rings,
/// with exact normals p / radius.
Mesh make_sphere(float radius, int segments);
/// Square in the xz-plane centred at the origin, side `size`, normal +y. With `squares` > 1 it is
/// cut into squares x squares cells; `parity` 0 or 1 keeps only the cells with (i + j) % 2 equal
/// to it (the two halves of a checkerboard share their edges exactly), -1 keeps all.
Mesh make_plane(float size, int squares = 1, int parity = -1);
/// Axis-aligned box centred at the origin with edge lengths `size`; flat faces.
Mesh make_box(Vec3 size);
/// Newell's teapot: 32 bicubic Bezier patches, each tessellated into `subdivisions`^2 quads
/// (2 triangles each), with exact patch normals (cross product of the partial derivatives).
/// Converted to +y up; original units (rim radius 1.4, height 3.15). `subdivisions` >= 1.
Mesh make_teapot(int subdivisions);

} // namespace shade
