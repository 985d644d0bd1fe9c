// Deterministic random numbers and sample warps for the ray tracer. Every pixel sample seeds its
// own generator from (pixel, sample index, seed), so results never depend on the thread count.
#pragma once

#include <cstdint>

#include "shade/math.h"
#include "shade/sampling.h" // reverse_bits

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
    Rng() = default; // a placeholder (a batch's idle lane), to be assigned before use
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
    std::uint64_t m_state = 0, m_inc = 1;
};

/// Stratum (i, j) of an nx x ny grid of `count` strata for index `s` (nx = ny = k when count = k^2,
/// else count x 1), jittered by (u1, u2).
inline Vec2 stratified(int s, int count, float u1, float u2) {
    int k = static_cast<int>(std::sqrt(static_cast<float>(count)) + 0.5f);
    if (k * k != count) return {(static_cast<float>(s) + u1) / static_cast<float>(count), u2};
    return {(static_cast<float>(s % k) + u1) / static_cast<float>(k),
            (static_cast<float>(s / k) + u2) / static_cast<float>(k)};
}

/// A hash-based nested uniform (Owen) scramble of a 32-bit fixed-point number in [0, 1):
/// each bit is flipped by a hash of the bits above it (Laine & Karras 2011, "Stratified
/// sampling for stochastic transparency", with Burley's constants). Works on the reversed bits,
/// where "above" becomes "below", so one multiply-xor chain carries the dependence.
inline std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
    x = reverse_bits(x);
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return reverse_bits(x);
}

/// The generator matrix of the second Sobol dimension (direction numbers all 1:
/// v_0 = 2^31, v_k = v_{k-1} ^ (v_{k-1} >> 1)), applied a byte at a time: t[b][x] is the XOR
/// of the columns that the set bits x of byte b of the index select.
struct Sobol1Table {
    std::uint32_t t[4][256];
    constexpr Sobol1Table() : t{} {
        std::uint32_t v[32] = {};
        v[0] = 1u << 31;
        for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
        for (int b = 0; b < 4; ++b)
            for (int x = 0; x < 256; ++x) {
                std::uint32_t r = 0;
                for (int bit = 0; bit < 8; ++bit)
                    if (x & (1 << bit)) r ^= v[8 * b + bit];
                t[b][x] = r;
            }
    }
};
inline constexpr Sobol1Table kSobol1{};

/// The first two dimensions of the Sobol sequence as 32-bit fixed point: the van der Corput
/// sequence and the dimension whose direction numbers are all 1. Together they are a
/// (0, 2)-sequence in base 2: every aligned power-of-two block of indices is stratified.
inline void sobol2(std::uint32_t index, std::uint32_t& x, std::uint32_t& y) {
    x = reverse_bits(index);
    y = kSobol1.t[0][index & 0xFF] ^ kSobol1.t[1][(index >> 8) & 0xFF] ^ kSobol1.t[2][(index >> 16) & 0xFF] ^
        kSobol1.t[3][index >> 24];
}

/// A pixel's low-discrepancy sample stream (Burley 2020, "Practical hash-based Owen
/// scrambling"): each pair of dimensions is a 2D Sobol point whose index is shuffled by an Owen
/// scramble and whose coordinates are Owen-scrambled, all seeded by (pixel, dimension, seed).
/// Sample s of a pixel always gives the same numbers, so the picture is independent of threads
/// and passes; within one pixel the first 2^k samples of every dimension pair are stratified.
class SobolSampler {
  public:
    SobolSampler(std::uint64_t pixel, std::uint32_t sample, std::uint32_t seed)
        : m_key(mix64(pixel * 0x9E3779B97F4A7C15ull ^ (static_cast<std::uint64_t>(seed) << 32))), m_sample(sample) {}
    /// The next two dimensions, each in [0, 1).
    Vec2 next2() {
        const std::uint64_t h = mix64(m_key + m_dimension++), h2 = mix64(h);
        std::uint32_t x, y;
        sobol2(owen_scramble(m_sample, static_cast<std::uint32_t>(h)), x, y);
        return {to_unit(owen_scramble(x, static_cast<std::uint32_t>(h >> 32))),
                to_unit(owen_scramble(y, static_cast<std::uint32_t>(h2)))};
    }
    /// The next dimension in [0, 1): the scrambled van der Corput coordinate of a fresh pair.
    float next1() {
        const std::uint64_t h = mix64(m_key + m_dimension++);
        const std::uint32_t x = reverse_bits(owen_scramble(m_sample, static_cast<std::uint32_t>(h)));
        return to_unit(owen_scramble(x, static_cast<std::uint32_t>(h >> 32)));
    }

  private:
    std::uint64_t m_key;
    std::uint32_t m_sample;
    std::uint64_t m_dimension = 0;
    static float to_unit(std::uint32_t v) { return static_cast<float>(v >> 8) * 0x1p-24f; }
};

} // namespace shade::detail
