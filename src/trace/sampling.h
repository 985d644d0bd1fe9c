// Deterministic random numbers and sample warps for the ray tracer. Every pixel sample seeds its
// own generator from (pixel, sample index, seed), so results never depend on the thread count.
#pragma once

#include <cstdint>

#include "shade/math.h"

namespace shade::detail {

/// SplitMix64 finaliser (Steele, Lea & Flood 2014), used to decorrelate seeds.
inline std::uint64_t mix64(std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// PCG32 (O'Neill 2014, "PCG: A family of simple fast space-efficient statistically good
/// algorithms for random number generation").
class Rng {
  public:
    Rng(std::uint64_t pixel, std::uint64_t sample, std::uint64_t seed) {
        m_inc = (mix64(seed * 0x100000001B3ull + sample) << 1) | 1u;
        m_state = mix64(pixel ^ mix64(sample + (seed << 32)));
        next();
    }
    std::uint32_t next() {
        const std::uint64_t old = m_state;
        m_state = old * 6364136223846793005ull + m_inc;
        const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        const auto rot = static_cast<std::uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
    }
    /// Uniform in [0, 1).
    float uniform() { return static_cast<float>(next() >> 8) * 0x1p-24f; }

  private:
    std::uint64_t m_state, m_inc;
};

/// Stratum (i, j) of an nx x ny grid of `count` strata for index `s` (nx = ny = k when count = k^2,
/// else count x 1), jittered by (u1, u2).
inline Vec2 stratified(int s, int count, float u1, float u2) {
    int k = static_cast<int>(std::sqrt(static_cast<float>(count)) + 0.5f);
    if (k * k != count) return {(static_cast<float>(s) + u1) / static_cast<float>(count), u2};
    return {(static_cast<float>(s % k) + u1) / static_cast<float>(k),
            (static_cast<float>(s / k) + u2) / static_cast<float>(k)};
}

/// An orthonormal basis with `n` as its third axis (Duff et al. 2017, "Building an orthonormal
/// basis, revisited").
inline void basis(Vec3 n, Vec3& t, Vec3& b) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float bb = n.x * n.y * a;
    t = {1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x};
    b = {bb, sign + n.y * n.y * a, -n.y};
}

} // namespace shade::detail
