// Small helpers shared by the tests.
#pragma once

#include <gtest/gtest.h>

#include "shade/math.h"
#include "shade/scene.h"

namespace shade::test {

/// Component-wise EXPECT_NEAR of two vectors.
inline void expect_near(Vec3 a, Vec3 b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}

/// Appends `m` to the scene's materials; returns its index.
inline std::uint32_t add_material(Scene& s, Material m) {
    s.materials.push_back(std::move(m));
    return static_cast<std::uint32_t>(s.materials.size() - 1);
}
/// Appends `m` and an object that places it with `t` (an exact sphere for the ray tracers when
/// sphere_radius > 0).
inline void add_object(Scene& s, Mesh m, std::uint32_t material, Mat4 t = {}, float sphere_radius = 0) {
    s.meshes.push_back(std::move(m));
    s.objects.push_back({"o", static_cast<std::uint32_t>(s.meshes.size() - 1), material, t, sphere_radius});
}
/// A material that reflects nothing locally (no diffuse, ambient or specular).
inline Material black() {
    Material m;
    m.diffuse = m.ambient = m.specular = {0, 0, 0};
    return m;
}
/// A Lambert material of albedo kd (no ambient).
inline Material lambert(float kd) {
    Material m = black();
    m.model = ReflectionModel::lambert;
    m.diffuse = {kd, kd, kd};
    return m;
}

} // namespace shade::test
