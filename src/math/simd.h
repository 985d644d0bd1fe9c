// Data-parallel building blocks for the renderers' inner loops: GCC/Clang vector extensions
// (compiler vectors, no intrinsics), eight lanes wide.
//
// The default build targets baseline x86-64 (SSE2), where the compiler splits an eight-lane
// operation into two four-lane ones; a kernel that wants the wider path at run time is declared
// SHADE_SIMD_KERNEL, which compiles it three times (AVX-512 with x86-64-v4, AVX2+FMA with
// x86-64-v3, and baseline) and lets the loader pick the best one the CPU runs (GCC's
// target_clones, resolved once through an ifunc). The vectors stay eight lanes in every clone:
// the AVX-512 one gains its mask registers and three-input logic, not width (about 1% of a
// raster-1m frame on an AVX-512 Zen 4). Kernels take their data through pointers, never vector
// values, so the clones share one calling convention.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

// The helpers below are always inlined into the kernel (and its clone) that calls them, so the
// note the compiler gives about 32-byte vector arguments without AVX (-Wpsabi, turned off in
// CMakeLists.txt) is about no real call.
namespace shade::simd {

inline constexpr int kLanes = 8;

using f32x8 = float __attribute__((vector_size(32)));
using i32x8 = std::int32_t __attribute__((vector_size(32)));
using u32x8 = std::uint32_t __attribute__((vector_size(32)));
// Four lanes (the tracer's sphere roots, in floats and in doubles).
using f32x4 = float __attribute__((vector_size(16)));
using i32x4 = std::int32_t __attribute__((vector_size(16)));
using f64x4 = double __attribute__((vector_size(32)));

// Not under the sanitizers: an ifunc resolver runs before their runtime is set up.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) &&               \
    !defined(__SANITIZE_THREAD__)
#define SHADE_SIMD_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SHADE_SIMD_KERNEL
#endif

// v in every lane, as a one-lane vector shuffled to all eight: GCC 12 builds f32x8{v, ..., v}
// lane by lane (insert chains, or stores and a reload through the stack) when v is loaded next
// to other fields of a struct, which a kernel's setup does for every triangle or light.
[[gnu::always_inline]] inline f32x8 splat(float v) {
    const f32x4 one{v};
    return __builtin_shufflevector(one, one, 0, 0, 0, 0, 0, 0, 0, 0);
}
[[gnu::always_inline]] inline i32x8 splat_i(std::int32_t v) {
    const i32x4 one{v};
    return __builtin_shufflevector(one, one, 0, 0, 0, 0, 0, 0, 0, 0);
}

[[gnu::always_inline]] inline f32x8 load(const float* p) {
    f32x8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline void store(float* p, f32x8 v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline i32x8 load(const std::int32_t* p) {
    i32x8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline void store(std::int32_t* p, i32x8 v) { std::memcpy(p, &v, sizeof v); }

// Lane-wise choice: m is a comparison result (all bits set where true).
[[gnu::always_inline]] inline f32x8 select(i32x8 m, f32x8 a, f32x8 b) { return m ? a : b; }
[[gnu::always_inline]] inline i32x8 select(i32x8 m, i32x8 a, i32x8 b) { return m ? a : b; }
// |x|: the sign bit cleared (as std::abs, -0 gives +0).
[[gnu::always_inline]] inline f32x8 abs(f32x8 x) {
    return reinterpret_cast<f32x8>(reinterpret_cast<i32x8>(x) & 0x7FFFFFFF);
}
[[gnu::always_inline]] inline f32x8 min(f32x8 a, f32x8 b) { return a < b ? a : b; }
[[gnu::always_inline]] inline f32x8 max(f32x8 a, f32x8 b) { return a > b ? a : b; }

// x, y, z from 24 consecutive values x0 y0 z0 x1 y1 z1 ... in a, b, c (eight each): an array of
// eight 3-vectors (Vec3, three indices) into lanes, in registers.
template <class V> [[gnu::always_inline]] inline void deinterleave3(V a, V b, V c, V (&out)[3]) {
    out[0] =
        __builtin_shufflevector(__builtin_shufflevector(a, b, 0, 3, 6, 9, 12, 15, 0, 0), c, 0, 1, 2, 3, 4, 5, 10, 13);
    out[1] =
        __builtin_shufflevector(__builtin_shufflevector(a, b, 1, 4, 7, 10, 13, 0, 0, 0), c, 0, 1, 2, 3, 4, 8, 11, 14);
    out[2] =
        __builtin_shufflevector(__builtin_shufflevector(a, b, 2, 5, 8, 11, 14, 0, 0, 0), c, 0, 1, 2, 3, 4, 9, 12, 15);
}
// The inverse: x0 y0 z0 x1 y1 z1 ... x7 y7 z7 in out[0], out[1], out[2].
template <class V> [[gnu::always_inline]] inline void interleave3(V x, V y, V z, V (&out)[3]) {
    out[0] = __builtin_shufflevector(__builtin_shufflevector(x, y, 0, 8, 0, 1, 9, 0, 2, 10), z, 0, 1, 8, 3, 4, 9, 6, 7);
    out[1] =
        __builtin_shufflevector(__builtin_shufflevector(x, y, 0, 3, 11, 0, 4, 12, 0, 5), z, 10, 1, 2, 11, 4, 5, 12, 7);
    out[2] =
        __builtin_shufflevector(__builtin_shufflevector(x, y, 13, 0, 6, 14, 0, 7, 15, 0), z, 0, 13, 2, 3, 14, 5, 6, 15);
}
// Eight 4-vectors (four 32-bit fields each, q[l] the lane l of every field) and their four fields in
// lanes, each way: a 4 x 8 transpose in registers.
[[gnu::always_inline]] inline void transpose_4x8(const i32x4 (&q)[kLanes], i32x8 (&f)[4]) {
    const i32x8 p0 = __builtin_shufflevector(q[0], q[4], 0, 1, 2, 3, 4, 5, 6, 7);
    const i32x8 p1 = __builtin_shufflevector(q[1], q[5], 0, 1, 2, 3, 4, 5, 6, 7);
    const i32x8 p2 = __builtin_shufflevector(q[2], q[6], 0, 1, 2, 3, 4, 5, 6, 7);
    const i32x8 p3 = __builtin_shufflevector(q[3], q[7], 0, 1, 2, 3, 4, 5, 6, 7);
    const i32x8 t0 = __builtin_shufflevector(p0, p1, 0, 8, 1, 9, 4, 12, 5, 13);
    const i32x8 t1 = __builtin_shufflevector(p0, p1, 2, 10, 3, 11, 6, 14, 7, 15);
    const i32x8 t2 = __builtin_shufflevector(p2, p3, 0, 8, 1, 9, 4, 12, 5, 13);
    const i32x8 t3 = __builtin_shufflevector(p2, p3, 2, 10, 3, 11, 6, 14, 7, 15);
    f[0] = __builtin_shufflevector(t0, t2, 0, 1, 8, 9, 4, 5, 12, 13);
    f[1] = __builtin_shufflevector(t0, t2, 2, 3, 10, 11, 6, 7, 14, 15);
    f[2] = __builtin_shufflevector(t1, t3, 0, 1, 8, 9, 4, 5, 12, 13);
    f[3] = __builtin_shufflevector(t1, t3, 2, 3, 10, 11, 6, 7, 14, 15);
}
[[gnu::always_inline]] inline void transpose_4x8(const i32x8 (&f)[4], i32x4 (&q)[kLanes]) {
    const i32x8 t0 = __builtin_shufflevector(f[0], f[1], 0, 8, 1, 9, 4, 12, 5, 13);
    const i32x8 t1 = __builtin_shufflevector(f[0], f[1], 2, 10, 3, 11, 6, 14, 7, 15);
    const i32x8 t2 = __builtin_shufflevector(f[2], f[3], 0, 8, 1, 9, 4, 12, 5, 13);
    const i32x8 t3 = __builtin_shufflevector(f[2], f[3], 2, 10, 3, 11, 6, 14, 7, 15);
    const i32x8 r[4] = {__builtin_shufflevector(t0, t2, 0, 1, 8, 9, 4, 5, 12, 13),
                        __builtin_shufflevector(t0, t2, 2, 3, 10, 11, 6, 7, 14, 15),
                        __builtin_shufflevector(t1, t3, 0, 1, 8, 9, 4, 5, 12, 13),
                        __builtin_shufflevector(t1, t3, 2, 3, 10, 11, 6, 7, 14, 15)};
    for (int k = 0; k < 4; ++k) {
        q[k] = __builtin_shufflevector(r[k], r[k], 0, 1, 2, 3);
        q[k + 4] = __builtin_shufflevector(r[k], r[k], 4, 5, 6, 7);
    }
}

// Whether any lane of m is set: the two halves ORed, then the two 64-bit words (a loop over the
// eight lanes becomes eight extracts in GCC).
[[gnu::always_inline]] inline bool any(i32x8 m) {
    using u64x4 = std::uint64_t __attribute__((vector_size(32)));
    using u64x2 = std::uint64_t __attribute__((vector_size(16)));
    u64x4 v;
    std::memcpy(&v, &m, sizeof v);
    const u64x2 o = u64x2{v[0], v[1]} | u64x2{v[2], v[3]};
    return (o[0] | o[1]) != 0;
}
[[gnu::always_inline]] inline bool all(i32x8 m) { return !any(~m); }

// std::sqrt, for one lane or lane by lane: correctly rounded, so a kernel that must give the
// scalar path's bits can use it. The lane loop is one vector square root where the CPU has one
// (the build's -fno-math-errno lets the compiler vectorise it: CMakeLists.txt).
[[gnu::always_inline]] inline float sqrt_exact(float x) { return std::sqrt(x); }
[[gnu::always_inline]] inline f32x8 sqrt_exact(f32x8 x) {
    for (int i = 0; i < kLanes; ++i) x[i] = std::sqrt(x[i]);
    return x;
}
[[gnu::always_inline]] inline double sqrt_exact(double x) { return std::sqrt(x); }
[[gnu::always_inline]] inline f64x4 sqrt_exact(f64x4 x) {
    for (int i = 0; i < 4; ++i) x[i] = std::sqrt(x[i]);
    return x;
}

} // namespace shade::simd
