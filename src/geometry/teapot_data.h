// Newell's teapot control data (see teapot_data.cpp for provenance).
#pragma once
#include <array>
#include <cstdint>

namespace shade::detail {
inline constexpr std::size_t kTeapotPatchCount = 32;
inline constexpr std::size_t kTeapotPointCount = 290;
/// Per patch 16 zero-based control point indices, 4 rows of 4.
extern const std::array<std::array<std::uint16_t, 16>, kTeapotPatchCount> kTeapotPatches;
/// Control points, z up.
extern const std::array<std::array<float, 3>, kTeapotPointCount> kTeapotPoints;
} // namespace shade::detail
