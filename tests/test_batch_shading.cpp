// The batch kernel (src/shading/batch_shading.h) against the scalar shading path, shade_terms,
// on random surfaces, materials and lights: the two are separate code paths (eight lanes with
// masks instead of early returns, normalisation in the kernel) of the same equations, so they
// must agree to float rounding. And with exact math, to the fast functions' error bounds.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "shading/batch_shading.h"

namespace shade {
namespace {

Vec3 random_unit(std::mt19937& g) {
    std::normal_distribution<float> n;
    return normalize(Vec3{n(g), n(g), n(g)});
}
Rgb random_color(std::mt19937& g, float scale = 1) {
    std::uniform_real_distribution<float> u(0, scale);
    return {u(g), u(g), u(g)};
}

Light random_light(std::mt19937& g) {
    std::uniform_real_distribution<float> u(0, 1);
    const LightColor c{random_color(g, 0.3f), random_color(g, 2), random_color(g, 2)};
    const Attenuation a{u(g), 0.5f * u(g), 0.2f + u(g)};
    const Vec3 pos = random_unit(g) * (1 + 3 * u(g));
    switch (std::uniform_int_distribution<int>(0, 3)(g)) {
    case 0:
        return DirectionalLight{random_unit(g), c};
    case 1:
        return PointLight{pos, a, c};
    default: {
        SpotLight s;
        s.position = pos;
        s.direction = normalize(-pos + random_unit(g) * 0.5f); // towards the points near the origin
        s.cutoff = radians(10 + 70 * u(g));
        s.exponent = u(g) < 0.2f ? 0.0f : 40 * u(g);
        if (u(g) < 0.5f) s.exponent = std::round(s.exponent);
        if (u(g) < 0.5f) s.inner_cutoff = s.cutoff * u(g);
        s.attenuation = a;
        s.color = c;
        return s;
    }
    }
}

Material random_material(std::mt19937& g) {
    std::uniform_real_distribution<float> u(0, 1);
    Material m;
    const ReflectionModel models[] = {ReflectionModel::lambert, ReflectionModel::phong, ReflectionModel::blinn_phong};
    m.model = models[std::uniform_int_distribution<int>(0, 2)(g)];
    m.ambient = random_color(g);
    m.diffuse = random_color(g);
    m.specular = random_color(g);
    m.shininess = u(g) < 0.1f ? 0.0f : std::exp2(8 * u(g));
    if (u(g) < 0.5f) m.shininess = std::round(m.shininess); // integers up to 256 take square and multiply
    m.normalized = u(g) < 0.3f;
    if (u(g) < 0.3f) m.emission = random_color(g);
    m.two_sided_emission = u(g) < 0.5f;
    return m;
}

// The error relative to b, absolute below 1 (a display's white): where terms cancel to a dark
// colour (n.l near 0 under a bright light) a relative error says nothing of what one sees.
float relative_error(Rgb a, Rgb b) {
    const Rgb d = a - b;
    return max_component(Rgb{std::abs(d.x), std::abs(d.y), std::abs(d.z)}) / std::max(max_component(b), 1.0f);
}

TEST(BatchShading, AcceptsTheClassicModelsWithoutTexturesOrFresnel) {
    Material m;
    EXPECT_TRUE(BatchShader::accepts(m));
    m.model = ReflectionModel::pbr;
    EXPECT_FALSE(BatchShader::accepts(m));
    m.model = ReflectionModel::phong;
    m.fresnel_specular = true;
    EXPECT_FALSE(BatchShader::accepts(m));
}

TEST(BatchShading, RunsOfVectorsAndMaterialIndicesGiveEachVectorsOwnResult) {
    // One call over a run of four vectors, for the third of three materials, gives the bits of
    // four one-vector calls of a shader that knows only that material: the run's offsets and the
    // material's place among the per-light terms (BatchShader::reset) are right.
    std::mt19937 g(9);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int scene = 0; scene < 50; ++scene) {
        std::vector<Light> lights;
        for (int k = 0; k < 1 + scene % 4; ++k) lights.push_back(random_light(g));
        const LightingEnvironment env{random_color(g, 0.2f), lights, LightingEquation::opengl, MathMode::fast};
        const Material mats[3] = {random_material(g), random_material(g), random_material(g)};
        const Viewer viewer{true, Vec3{u(g), u(g), u(g)} * 3.0f, {0, 0, 1}};
        const BatchShader all(env, viewer, mats), one(env, viewer, {&mats[2], 1});
        constexpr int kRun = 4, kN = kRun * ShadeBatch::kSize;
        alignas(32) float p[3][kN], n[3][kN], out[3][kN];
        alignas(32) std::int32_t back[kN];
        for (int i = 0; i < kN; ++i) {
            for (int c = 0; c < 3; ++c) p[c][i] = u(g), n[c][i] = u(g);
            n[1][i] += 1.5f; // mostly up
            back[i] = i % 5 == 0 ? -1 : 0;
        }
        all.shade(2, {p[0], p[1], p[2], n[0], n[1], n[2], back, out[0], out[1], out[2]}, kRun);
        for (int v = 0; v < kRun; ++v) {
            const int o = v * ShadeBatch::kSize;
            ShadeBatch b;
            one.shade(0, {p[0] + o, p[1] + o, p[2] + o, n[0] + o, n[1] + o, n[2] + o, back + o, b.r, b.g, b.b});
            for (int l = 0; l < ShadeBatch::kSize; ++l) {
                ASSERT_EQ(out[0][o + l], b.r[l]) << "scene " << scene << " vector " << v << " lane " << l;
                ASSERT_EQ(out[1][o + l], b.g[l]) << "scene " << scene << " vector " << v << " lane " << l;
                ASSERT_EQ(out[2][o + l], b.b[l]) << "scene " << scene << " vector " << v << " lane " << l;
            }
        }
    }
}

TEST(BatchShading, EqualsTheScalarPathOnRandomInputs) {
    std::mt19937 g(42);
    std::uniform_real_distribution<float> u(-1, 1);
    double worst = 0, worst_exact = 0;
    for (int scene = 0; scene < 400; ++scene) {
        std::vector<Light> lights;
        const int nlights = std::uniform_int_distribution<int>(0, 5)(g);
        for (int k = 0; k < nlights; ++k) lights.push_back(random_light(g));
        const LightingEquation eq = scene % 2 ? LightingEquation::opengl : LightingEquation::lecture;
        LightingEnvironment env{random_color(g, 0.2f), lights, eq, MathMode::fast};
        LightingEnvironment exact_env = env;
        exact_env.math = MathMode::exact;
        const Material m = random_material(g);
        ASSERT_TRUE(BatchShader::accepts(m));
        for (int b = 0; b < 8; ++b) {
            // A perspective viewer at a random point, or an orthographic one along a random direction.
            Viewer viewer;
            viewer.perspective = b % 4 != 3;
            viewer.eye = Vec3{u(g), u(g), u(g)} * 3.0f;
            viewer.to_viewer = random_unit(g) * (0.5f + std::abs(u(g))); // the kernel normalises it
            const BatchShader shader(env, viewer, {&m, 1});
            ShadeBatch batch{};
            const int count = 1 + b % ShadeBatch::kSize;
            Vec3 p[ShadeBatch::kSize], n[ShadeBatch::kSize], v[ShadeBatch::kSize];
            for (int k = 0; k < count; ++k) {
                p[k] = Vec3{u(g), u(g), u(g)} * 0.7f;
                v[k] = normalize(viewer.perspective ? viewer.eye - p[k] : viewer.to_viewer);
                // Mostly facing the viewer, sometimes grazing or turned away.
                n[k] = normalize(v[k] * (0.05f + std::abs(u(g))) + random_unit(g) * 0.8f);
                const float len = 0.5f + std::abs(u(g)); // the kernel normalises its inputs
                batch.px[k] = p[k].x, batch.py[k] = p[k].y, batch.pz[k] = p[k].z;
                batch.nx[k] = n[k].x * len, batch.ny[k] = n[k].y * len, batch.nz[k] = n[k].z * len;
                batch.back[k] = k % 3 == 0 ? -1 : 0;
            }
            shader.shade(0, batch.lanes());
            for (int k = 0; k < count; ++k) {
                ShadingTerms t = shade_terms(m, p[k], n[k], v[k], env);
                ShadingTerms te = shade_terms(m, p[k], n[k], v[k], exact_env);
                if (batch.back[k] && !m.two_sided_emission) t.emission = te.emission = {0, 0, 0};
                const Rgb got{batch.r[k], batch.g[k], batch.b[k]};
                const float err = relative_error(got, t.total()), err_exact = relative_error(got, te.total());
                worst = std::max<double>(worst, err);
                worst_exact = std::max<double>(worst_exact, err_exact);
                // Float rounding, and the kernel's own normalisation of n and v (inputs of other
                // lengths, so other roundings), which the lobe's exponent amplifies.
                ASSERT_LE(err, 1e-6f * (4 + m.shininess)) << "scene " << scene << " lane " << k << " model "
                                                          << static_cast<int>(m.model) << " shininess " << m.shininess;
                // Against the C library: the fast functions' bounds (theory.md#fast-math) as well.
                ASSERT_LE(err_exact, 3e-6f * (4 + m.shininess)) << "scene " << scene << " lane " << k;
            }
        }
    }
    RecordProperty("worst_relative_error_vs_scalar_fast", std::to_string(worst));
    RecordProperty("worst_relative_error_vs_scalar_exact", std::to_string(worst_exact));
}

} // namespace
} // namespace shade
