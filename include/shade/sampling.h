// Sample warps and discrete distributions: maps from uniform numbers in [0, 1)^n to directions,
// points and indices with known densities. Pure math (the math module), shared by the camera's
// lens, the BSDFs' and the lights' sampling and their tests (tests/test_sampling.cpp checks each
// against its pdf with a chi-square test). docs/theory.md#sampling gives the formulas.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shade/math.h"

namespace shade {

/// An orthonormal basis with unit `n` as its third axis (Duff et al. 2017, "Building an
/// orthonormal basis, revisited").
inline void orthonormal_basis(Vec3 n, Vec3& t, Vec3& b) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float bb = n.x * n.y * a;
    t = {1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x};
    b = {bb, sign + n.y * n.y * a, -n.y};
}

/// Reverses the bits of a 32-bit word.
inline std::uint32_t reverse_bits(std::uint32_t x) {
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
    x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
    return (x >> 16) | (x << 16);
}

/// The van der Corput radical inverse in base 2 of `i`, in [0, 1): its bits mirrored about the point.
inline float radical_inverse(std::uint32_t i) { return static_cast<float>(reverse_bits(i)) * 0x1p-32f; }

/// A local frame (tangent, bitangent, normal) for moving directions between world and local
/// coordinates, where the normal is +z.
struct Frame {
    Vec3 t, b, n;
    explicit Frame(Vec3 normal) : n(normal) { orthonormal_basis(normal, t, b); }
    Vec3 to_local(Vec3 v) const { return {dot(v, t), dot(v, b), dot(v, n)}; }
    Vec3 to_world(Vec3 v) const { return t * v.x + b * v.y + n * v.z; }
};

/// Uniform point on the unit disc (Shirley & Chiu 1997, concentric map); density 1/pi.
Vec2 sample_disc_concentric(Vec2 u);

/// Cosine-weighted direction about +z (Malley's method); density cos(theta) / pi.
Vec3 sample_cosine_hemisphere(Vec2 u);
inline float cosine_hemisphere_pdf(float cos_theta) { return cos_theta > 0 ? cos_theta / kPi : 0.0f; }

/// Uniform direction on the unit sphere; density 1 / (4 pi).
Vec3 sample_uniform_sphere(Vec2 u);
inline constexpr float kUniformSpherePdf = 1 / (4 * kPi);

/// Uniform direction in the cone about +z of half-angle acos(cos_max); density
/// 1 / (2 pi (1 - cos_max)).
Vec3 sample_uniform_cone(Vec2 u, float cos_max);
inline float uniform_cone_pdf(float cos_max) { return 1 / (2 * kPi * (1 - cos_max)); }

/// Direction about +z with density (e + 1) / (2 pi) cos^e(theta) (the Phong lobe; e >= 0).
Vec3 sample_cosine_power(Vec2 u, float e);
inline float cosine_power_pdf(float cos_theta, float e) {
    return cos_theta > 0 ? (e + 1) / (2 * kPi) * std::pow(cos_theta, e) : 0.0f;
}

/// Uniform barycentrics (b1, b2) on a triangle (Heitz 2019, "A low-distortion map between
/// triangle and square"); the point is (1 - b1 - b2) p0 + b1 p1 + b2 p2, density 1 / area.
Vec2 sample_triangle(Vec2 u);

/// A piecewise-constant distribution over n bins with the given non-negative weights.
class Distribution1D {
  public:
    Distribution1D() = default;
    /// Weights must be finite and >= 0; an all-zero (or empty) set gives an empty distribution.
    explicit Distribution1D(std::span<const float> weights);
    /// Whether there is anything to sample.
    bool empty() const { return m_total <= 0; }
    std::size_t size() const { return m_pmf.size(); }
    /// The sum of the weights.
    double total() const { return m_total; }
    /// The bin holding u in [0, 1), with its probability and u remapped to [0, 1) within it
    /// (bin 0 with probability 0 when the distribution is empty).
    std::size_t sample(float u, float& pmf, float& u_remapped) const;
    /// The probability of bin i.
    float pmf(std::size_t i) const { return i < m_pmf.size() ? m_pmf[i] : 0.0f; }

  private:
    std::vector<float> m_pmf;
    std::vector<double> m_cdf; // m_cdf[i] = sum of pmf below bin i; m_cdf.back() = 1
    double m_total = 0;
};

/// A piecewise-constant density over [0, 1)^2 on a width x height grid (rows are v): the
/// marginal over rows, then the conditional within the row (PBR 4th ed., A.5.6).
class Distribution2D {
  public:
    Distribution2D() = default;
    /// `weights` is row-major, width x height, finite and >= 0.
    Distribution2D(std::span<const float> weights, int width, int height);
    bool empty() const { return m_marginal.empty(); }
    /// A point in [0, 1)^2 and its density with respect to area in [0, 1)^2.
    Vec2 sample(Vec2 u, float& pdf) const;
    /// The density at a point of [0, 1)^2.
    float pdf(Vec2 p) const;

  private:
    int m_width = 0, m_height = 0;
    std::vector<Distribution1D> m_rows;
    Distribution1D m_marginal;
};

} // namespace shade
