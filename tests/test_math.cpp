// Math: matrix algebra and the camera/projection transforms against hand-computed values.
#include <gtest/gtest.h>

#include "test_util.h"

#include "shade/math.h"
#include "shade/scene.h"

using namespace shade;

using test::expect_near;

TEST(Math, RotateIsRightHanded) {
    // +90 degrees about +z takes +x to +y (counter-clockwise seen from +z).
    expect_near(transform_vector(rotate(radians(90), {0, 0, 1}), {1, 0, 0}), {0, 1, 0});
    expect_near(transform_vector(rotate(radians(90), {1, 0, 0}), {0, 1, 0}), {0, 0, 1});
    expect_near(transform_vector(rotate(radians(90), {0, 1, 0}), {0, 0, 1}), {1, 0, 0});
}

TEST(Math, InverseTimesMatrixIsIdentity) {
    const Mat4 m = translate({1, -2, 3}) * rotate(0.7f, {1, 2, 3}) * scale({2, 0.5f, 3});
    const Mat4 p = m * inverse(m);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(p.m[i][j], i == j ? 1.0f : 0.0f, 1e-5f);
    EXPECT_NEAR(determinant(m), 3.0f, 1e-4f);
}

TEST(Math, SingularInverseIsZero) {
    const Mat4 z = inverse(scale({1, 0, 1}));
    EXPECT_EQ(z.m[0][0], 0.0f);
    EXPECT_EQ(determinant(scale({1, 0, 1})), 0.0f);
}

TEST(Math, NormalizeZeroStaysZero) {
    const Vec3 z = normalize({0, 0, 0});
    EXPECT_EQ(z, (Vec3{0, 0, 0}));
}

TEST(Math, CameraLooksDownMinusZ) {
    const Mat4 w = world_from_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0});
    expect_near(transform_point(w, {0, 0, -5}), {0, 0, 0});
    expect_near(transform_vector(w, {1, 0, 0}), {1, 0, 0});
}

TEST(Math, PerspectiveMapsNearAndFarToMinusOneAndOne) {
    const Mat4 p = perspective(radians(90), 1, 1, 10);
    EXPECT_NEAR(transform_point(p, {0, 0, -1}).z, -1, 1e-6f);
    EXPECT_NEAR(transform_point(p, {0, 0, -10}).z, 1, 1e-5f);
    // 45 degrees off-axis lands on the edge of a 90-degree frustum.
    EXPECT_NEAR(transform_point(p, {2, 0, -2}).x, 1, 1e-6f);
}

TEST(Math, OrthographicHeight) {
    const Mat4 o = orthographic(4, 2, 1, 3);
    EXPECT_NEAR(transform_point(o, {0, 2, -2}).y, 1, 1e-6f);
    EXPECT_NEAR(transform_point(o, {4, 0, -2}).x, 1, 1e-6f);
    EXPECT_NEAR(transform_point(o, {0, 0, -1}).z, -1, 1e-6f);
}

TEST(Math, CameraMatricesDeriveNearFarFromBounds) {
    Camera c;
    c.position = {0, 0, 10};
    Bounds3 b;
    b.extend(Vec3{-1, -1, -1});
    b.extend(Vec3{1, 1, 1});
    const CameraMatrices m = camera_matrices(c, 1, b);
    EXPECT_LT(m.near, 9.0f);
    EXPECT_GT(m.near, 8.0f);
    EXPECT_GT(m.far, 11.0f);
    EXPECT_LT(m.far, 12.0f);
}
