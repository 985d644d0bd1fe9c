// 3-vectors over a lane type F, float for one value or simd::f32x8 (or f32x4) for several,
// with the math.h functions the kernels need written once: each gives, lane by lane, the bits of
// the scalar function (the same float operations in the same order; the build has no FMA
// contraction). Internal to the library; always inlined (see simd.h on the kernels' clones).
#pragma once

#include "math/fast_math.h"
#include "shade/math.h"

namespace shade::kernel {

template <class F> struct V3 { F x, y, z; };
template <class F> [[gnu::always_inline]] inline V3<F> splat3(Vec3 a) {
    return {fast::broadcast<F>(a.x), fast::broadcast<F>(a.y), fast::broadcast<F>(a.z)};
}
template <class F> [[gnu::always_inline]] inline V3<F> operator+(V3<F> a, V3<F> b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class F> [[gnu::always_inline]] inline V3<F> operator-(V3<F> a, V3<F> b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class F> [[gnu::always_inline]] inline V3<F> operator-(V3<F> a) { return {-a.x, -a.y, -a.z}; }
template <class F> [[gnu::always_inline]] inline V3<F> operator*(V3<F> a, F s) { return {a.x * s, a.y * s, a.z * s}; }
template <class F> [[gnu::always_inline]] inline F dot(V3<F> a, V3<F> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class F, class M> [[gnu::always_inline]] inline V3<F> select3(M m, V3<F> a, V3<F> b) {
    return {fast::select(m, a.x, b.x), fast::select(m, a.y, b.y), fast::select(m, a.z, b.z)};
}
/// shade::cross.
template <class F> [[gnu::always_inline]] inline V3<F> cross(V3<F> a, V3<F> b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// shade::normalize: std::sqrt and a division (a zero vector stays zero).
template <class F> [[gnu::always_inline]] inline V3<F> normalize(V3<F> a) {
    const F len2 = dot(a, a);
    const auto ok = len2 > 0.0f;
    return select3(ok, a * (1.0f / simd::sqrt_exact(fast::select(ok, len2, F{} + 1.0f))), V3<F>{F{}, F{}, F{}});
}
/// shade::transform_point (divided by w where the matrix makes w != 1).
template <class F> [[gnu::always_inline]] inline V3<F> transform_point(const Mat4& a, V3<F> p) {
    const auto& m = a.m;
    const V3<F> r{m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
                  m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
                  m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
    const F w = m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3];
    return select3(w == 1.0f, r, r * (1.0f / w));
}
/// shade::transform_vector.
template <class F> [[gnu::always_inline]] inline V3<F> transform_vector(const Mat4& a, V3<F> v) {
    const auto& m = a.m;
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}
/// shade::transform_homogeneous: the clip-space x, y, z, w.
template <class F> [[gnu::always_inline]] inline void transform_homogeneous(const Mat4& a, V3<F> p, F (&c)[4]) {
    const auto& m = a.m;
    for (int r = 0; r < 4; ++r) c[r] = m[r][0] * p.x + m[r][1] * p.y + m[r][2] * p.z + m[r][3];
}

} // namespace shade::kernel
