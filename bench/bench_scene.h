// The light rig the benchmarks share: one directional, two point and one spot light, and the
// porcelain material of the teapot.
#pragma once

#include "shade/scene.h"

namespace shade::bench {

inline void add_four_lights(Scene& s) {
    s.lights.push_back(
        DirectionalLight{normalize(Vec3{-0.4f, -1, -0.3f}), {{0, 0, 0}, {0.6f, 0.6f, 0.6f}, {0.6f, 0.6f, 0.6f}}});
    PointLight p1, p2;
    p1.position = {3, 4, 3};
    p1.attenuation = {1, 0.05f, 0.01f};
    p2.position = {-4, 2, 2};
    p2.attenuation = {1, 0.1f, 0.02f};
    s.lights.push_back(p1);
    s.lights.push_back(p2);
    SpotLight sp;
    sp.position = {0, 6, 1};
    sp.direction = normalize(Vec3{0, -1, -0.2f});
    sp.cutoff = radians(35);
    sp.exponent = 10;
    sp.attenuation = {1, 0, 0};
    s.lights.push_back(sp);
}

inline Material porcelain() {
    Material m;
    m.model = ReflectionModel::blinn_phong;
    m.diffuse = m.ambient = {0.7f, 0.2f, 0.15f};
    m.specular = {0.8f, 0.8f, 0.8f};
    m.shininess = 64;
    return m;
}

} // namespace shade::bench
