// Small helpers shared by the tests.
#pragma once

#include <gtest/gtest.h>

#include "shade/math.h"

namespace shade::test {

/// Component-wise EXPECT_NEAR of two vectors.
inline void expect_near(Vec3 a, Vec3 b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}

} // namespace shade::test
