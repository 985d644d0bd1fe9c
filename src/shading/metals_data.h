// The generated table of measured metals (metals_data.cpp, made by tools/derive_metals.py).
#pragma once
#include <array>

#include "shade/shading.h"

namespace shade::detail {
extern const std::array<MeasuredMetal, 6> kMeasuredMetals;
} // namespace shade::detail
