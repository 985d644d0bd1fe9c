// Small fixed-size linear algebra for shade: 2/3/4-vectors, 4x4 matrices and the transforms the
// scene and the cameras need. Single precision, as a GPU computes, so shade's numbers can be
// compared with a shader's. Everything is inline: these are the hot paths of every renderer.
// Conventions (docs/conventions.md): right-handed, +y up, matrices act on column vectors.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace shade {

inline constexpr float kPi = std::numbers::pi_v<float>;

/// Degrees to radians.
constexpr float radians(float degrees) { return degrees * (kPi / 180.0f); }
/// Radians to degrees.
constexpr float degrees(float radians) { return radians * (180.0f / kPi); }

/// A 2-vector (texture coordinates, screen positions).
struct Vec2 {
    float x = 0, y = 0;
    friend constexpr bool operator==(Vec2, Vec2) = default;
};
constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator*(Vec2 a, float s) { return {a.x * s, a.y * s}; }
constexpr Vec2 operator/(Vec2 a, float s) { return {a.x / s, a.y / s}; }

/// A 3-vector: points, directions, normals and (through `Rgb`) linear RGB radiance.
struct Vec3 {
    float x = 0, y = 0, z = 0;

    constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr Vec3& operator+=(Vec3 b) {
        x += b.x;
        y += b.y;
        z += b.z;
        return *this;
    }
    constexpr Vec3& operator-=(Vec3 b) {
        x -= b.x;
        y -= b.y;
        z -= b.z;
        return *this;
    }
    constexpr Vec3& operator*=(float s) {
        x *= s;
        y *= s;
        z *= s;
        return *this;
    }
    constexpr Vec3& operator*=(Vec3 b) {
        x *= b.x;
        y *= b.y;
        z *= b.z;
        return *this;
    }
    friend constexpr bool operator==(Vec3, Vec3) = default;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(float s, Vec3 a) { return a * s; }
/// Component-wise (Hadamard) product: the lecture's "⊗" for colours.
constexpr Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
constexpr Vec3 operator/(Vec3 a, float s) { return a * (1.0f / s); }

constexpr float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
/// Unit vector along `a`; a zero vector stays zero (never NaN).
inline Vec3 normalize(Vec3 a) {
    const float len2 = dot(a, a);
    return len2 > 0 ? a * (1.0f / std::sqrt(len2)) : Vec3{};
}
constexpr Vec3 min(Vec3 a, Vec3 b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
constexpr Vec3 max(Vec3 a, Vec3 b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
constexpr Vec3 lerp(Vec3 a, Vec3 b, float t) { return a * (1 - t) + b * t; }
inline bool is_finite(Vec3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }
constexpr float max_component(Vec3 a) { return std::max(a.x, std::max(a.y, a.z)); }

/// A homogeneous 4-vector (clip-space positions).
struct Vec4 {
    float x = 0, y = 0, z = 0, w = 0;
};

/// Axis-aligned bounding box; empty when `lo > hi`.
struct Bounds3 {
    Vec3 lo{INFINITY, INFINITY, INFINITY};
    Vec3 hi{-INFINITY, -INFINITY, -INFINITY};
    void extend(Vec3 p) {
        lo = min(lo, p);
        hi = max(hi, p);
    }
    void extend(const Bounds3& b) {
        lo = min(lo, b.lo);
        hi = max(hi, b.hi);
    }
    bool empty() const { return lo.x > hi.x; }
    Vec3 center() const { return (lo + hi) * 0.5f; }
};

/// A 4x4 matrix, row-major storage `m[row][col]`, acting on column vectors: `p' = M p`.
struct Mat4 {
    std::array<std::array<float, 4>, 4> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};

    static Mat4 identity() { return {}; }
    friend bool operator==(const Mat4&, const Mat4&) = default;
};

Mat4 operator*(const Mat4& a, const Mat4& b);
/// Transposed matrix.
Mat4 transpose(const Mat4& a);
/// General inverse (cofactors). A singular matrix gives the zero matrix; check `determinant`.
Mat4 inverse(const Mat4& a);
/// Determinant of `a`.
float determinant(const Mat4& a);

/// Transform a point (w = 1, then divided by w when the matrix is projective).
inline Vec3 transform_point(const Mat4& a, Vec3 p) {
    const auto& m = a.m;
    Vec3 r{m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
           m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
           m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
    const float w = m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3];
    return w == 1.0f ? r : r / w;
}
/// Transform a point to homogeneous clip space (no divide).
inline Vec4 transform_homogeneous(const Mat4& a, Vec3 p) {
    const auto& m = a.m;
    return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
            m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3],
            m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3]};
}
/// Transform a direction (ignores translation).
inline Vec3 transform_vector(const Mat4& a, Vec3 v) {
    const auto& m = a.m;
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

/// Translation by `t`.
Mat4 translate(Vec3 t);
/// Non-uniform scale by `s`.
Mat4 scale(Vec3 s);
/// Rotation by `angle` radians about `axis` (any length > 0), right-handed (counter-clockwise
/// looking down the axis towards the origin).
Mat4 rotate(float angle, Vec3 axis);
/// World-from-camera frame of a camera at `eye` looking at `target`; camera looks down -z.
/// Returns the identity frame rotated arbitrarily when `up` is parallel to the view direction
/// (callers validate first).
Mat4 world_from_camera(Vec3 eye, Vec3 target, Vec3 up);
/// OpenGL-style perspective projection (clip z in [-w, w]) with vertical field of view
/// `fov_y` radians, aspect = width / height, near and far > 0.
Mat4 perspective(float fov_y, float aspect, float near, float far);
/// OpenGL-style orthographic projection of a view `height` world units tall.
Mat4 orthographic(float height, float aspect, float near, float far);

} // namespace shade
