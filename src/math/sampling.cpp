// Sample warps and discrete distributions (include/shade/sampling.h, docs/theory.md#sampling).
#include "shade/sampling.h"

#include <algorithm>

namespace shade {

Vec2 sample_disc_concentric(Vec2 u) {
    const float a = 2 * u.x - 1, b = 2 * u.y - 1;
    if (a == 0 && b == 0) return {0, 0};
    float r, phi;
    if (std::abs(a) > std::abs(b)) {
        r = a;
        phi = (kPi / 4) * (b / a);
    } else {
        r = b;
        phi = kPi / 2 - (kPi / 4) * (a / b);
    }
    return {r * std::cos(phi), r * std::sin(phi)};
}

Vec3 sample_cosine_hemisphere(Vec2 u) {
    const Vec2 d = sample_disc_concentric(u);
    const float z = std::sqrt(std::max(0.0f, 1 - d.x * d.x - d.y * d.y));
    return {d.x, d.y, z};
}

Vec3 sample_uniform_sphere(Vec2 u) {
    const float z = 1 - 2 * u.x;
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    const float phi = 2 * kPi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3 sample_uniform_cone(Vec2 u, float cos_max) {
    const float cos_t = 1 - u.x * (1 - cos_max);
    const float sin_t = std::sqrt(std::max(0.0f, 1 - cos_t * cos_t));
    const float phi = 2 * kPi * u.y;
    return {sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t};
}

Vec3 sample_cosine_power(Vec2 u, float e) {
    // Inverting the CDF of (e + 1) cos^e(theta) sin(theta): cos(theta) = (1 - u)^(1 / (e + 1)).
    const float cos_t = std::pow(1 - u.x, 1 / (e + 1));
    const float sin_t = std::sqrt(std::max(0.0f, 1 - cos_t * cos_t));
    const float phi = 2 * kPi * u.y;
    return {sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t};
}

Vec2 sample_triangle(Vec2 u) {
    float b0, b1;
    if (u.x < u.y) {
        b0 = u.x / 2;
        b1 = u.y - b0;
    } else {
        b1 = u.y / 2;
        b0 = u.x - b1;
    }
    return {b0, b1};
}

Distribution1D::Distribution1D(std::span<const float> weights) : m_pmf(weights.size()), m_cdf(weights.size() + 1) {
    double sum = 0;
    for (float w : weights) sum += w > 0 ? w : 0;
    m_total = sum;
    if (!(sum > 0)) {
        m_pmf.clear();
        m_cdf.clear();
        m_total = 0;
        return;
    }
    double acc = 0;
    for (std::size_t i = 0; i < weights.size(); ++i) {
        const double p = (weights[i] > 0 ? weights[i] : 0) / sum;
        m_pmf[i] = static_cast<float>(p);
        m_cdf[i] = acc;
        acc += p;
    }
    m_cdf.back() = 1;
}

std::size_t Distribution1D::sample(float u, float& pmf, float& u_remapped) const {
    if (empty()) {
        pmf = 0;
        u_remapped = u;
        return 0;
    }
    // The last bin whose cdf is <= u and whose probability is positive.
    const auto it = std::upper_bound(m_cdf.begin(), m_cdf.end() - 1, static_cast<double>(u));
    std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - m_cdf.begin() - 1, 0));
    while (i + 1 < m_pmf.size() && m_pmf[i] == 0) ++i;
    while (i > 0 && m_pmf[i] == 0) --i;
    pmf = m_pmf[i];
    const double width = m_cdf[i + 1] - m_cdf[i];
    u_remapped = width > 0 ? static_cast<float>(std::clamp((u - m_cdf[i]) / width, 0.0, 1.0)) : 0.5f;
    if (u_remapped >= 1) u_remapped = std::nextafter(1.0f, 0.0f);
    return i;
}

Distribution2D::Distribution2D(std::span<const float> weights, int width, int height)
    : m_width(width), m_height(height) {
    std::vector<float> row_sums(static_cast<std::size_t>(height));
    m_rows.reserve(static_cast<std::size_t>(height));
    for (int y = 0; y < height; ++y) {
        const auto row = weights.subspan(static_cast<std::size_t>(y) * width, static_cast<std::size_t>(width));
        m_rows.emplace_back(row);
        row_sums[static_cast<std::size_t>(y)] = static_cast<float>(m_rows.back().total());
    }
    m_marginal = Distribution1D(row_sums);
    if (m_marginal.empty()) m_rows.clear();
}

Vec2 Distribution2D::sample(Vec2 u, float& pdf) const {
    float pv, pu, uv, uu;
    const std::size_t y = m_marginal.sample(u.y, pv, uv);
    const std::size_t x = m_rows[y].sample(u.x, pu, uu);
    pdf = pv * pu * static_cast<float>(m_width) * static_cast<float>(m_height);
    return {(static_cast<float>(x) + uu) / static_cast<float>(m_width),
            (static_cast<float>(y) + uv) / static_cast<float>(m_height)};
}

float Distribution2D::pdf(Vec2 p) const {
    if (empty()) return 0;
    const int x = std::clamp(static_cast<int>(p.x * static_cast<float>(m_width)), 0, m_width - 1);
    const int y = std::clamp(static_cast<int>(p.y * static_cast<float>(m_height)), 0, m_height - 1);
    return m_marginal.pmf(static_cast<std::size_t>(y)) *
           m_rows[static_cast<std::size_t>(y)].pmf(static_cast<std::size_t>(x)) * static_cast<float>(m_width) *
           static_cast<float>(m_height);
}

} // namespace shade
