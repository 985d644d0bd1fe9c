// Optics of the shading core: Snell refraction, the Fresnel equations (dielectric, conductor,
// the lecture's conductor approximation, Schlick) against exact values and physical laws, and
// the measured metals.
#include <gtest/gtest.h>

#include "shade/shading.h"

using namespace shade;

TEST(Refract, SnellsLawHolds) {
    const Vec3 n{0, 1, 0};
    for (float eta : {1.33f, 1.5f, 1 / 1.5f, 2.4f})
        for (float deg : {0.0f, 10.0f, 30.0f, 40.0f, 60.0f, 85.0f}) {
            const float a = radians(deg);
            const Vec3 wi{std::sin(a), std::cos(a), 0};
            const auto wt = refract(wi, n, eta);
            const float sin_t = std::sin(a) / eta;
            if (sin_t >= 1) {
                EXPECT_FALSE(wt.has_value()) << eta << " " << deg; // total internal reflection
                continue;
            }
            ASSERT_TRUE(wt.has_value());
            EXPECT_NEAR(length(*wt), 1.0f, 1e-6f);
            EXPECT_LT(wt->y, 0.0f);                           // into the other side
            EXPECT_NEAR(-wt->x, sin_t, 1e-6f);                // eta_i sin_i = eta_t sin_t
            EXPECT_NEAR(dot(cross(wi, n), *wt), 0.0f, 1e-6f); // in the plane of incidence
        }
}

TEST(Refract, NormalIncidencePassesStraightAndCriticalAngle) {
    const auto wt = refract({0, 1, 0}, {0, 1, 0}, 1.5f);
    ASSERT_TRUE(wt);
    EXPECT_NEAR(wt->y, -1.0f, 1e-7f);
    const float critical = std::asin(1 / 1.5f);
    EXPECT_TRUE(refract({std::sin(critical - 1e-3f), std::cos(critical - 1e-3f), 0}, {0, 1, 0}, 1 / 1.5f));
    EXPECT_FALSE(refract({std::sin(critical + 1e-3f), std::cos(critical + 1e-3f), 0}, {0, 1, 0}, 1 / 1.5f));
}

TEST(Fresnel, DielectricExactValues) {
    EXPECT_NEAR(fresnel_dielectric(1, 1.5f), 0.04f, 1e-7f);
    EXPECT_NEAR(fresnel_dielectric(0, 1.5f), 1.0f, 1e-6f); // grazing
    EXPECT_NEAR(fresnel_dielectric(1, 1.333f), std::pow(0.333f / 2.333f, 2.0f), 1e-7f);
    // Brewster's angle tan(theta_B) = eta: the parallel amplitude vanishes.
    const float brewster = std::atan(1.5f);
    const FresnelAmplitudes r = fresnel_dielectric_amplitudes(std::cos(brewster), 1.5f);
    EXPECT_NEAR(r.parallel, 0.0f, 1e-6f);
    EXPECT_GT(std::abs(r.perpendicular), 0.1f);
    // Total internal reflection past the critical angle from inside.
    const float critical = std::asin(1 / 1.5f);
    EXPECT_EQ(fresnel_dielectric(std::cos(critical + 0.01f), 1 / 1.5f), 1.0f);
    EXPECT_LT(fresnel_dielectric(std::cos(critical - 0.01f), 1 / 1.5f), 1.0f);
    // From the other side: negative cosine inverts eta.
    EXPECT_FLOAT_EQ(fresnel_dielectric(-0.7f, 1.5f), fresnel_dielectric(0.7f, 1 / 1.5f));
}

TEST(Fresnel, ReflectancePlusTransmittanceIsOne) {
    // T from the transmission amplitudes t = 2 cos_i / (...), T = (eta cos_t / cos_i) (t_par^2 + t_perp^2) / 2.
    for (float eta : {1.2f, 1.5f, 2.4f, 1 / 1.5f})
        for (int i = 1; i <= 20; ++i) {
            const float cos_i = i / 20.0f;
            const float sin2_t = (1 - cos_i * cos_i) / (eta * eta);
            if (sin2_t >= 1) continue;
            const float cos_t = std::sqrt(1 - sin2_t);
            const float t_par = 2 * cos_i / (eta * cos_i + cos_t), t_perp = 2 * cos_i / (cos_i + eta * cos_t);
            const float T = eta * cos_t / cos_i * 0.5f * (t_par * t_par + t_perp * t_perp);
            EXPECT_NEAR(fresnel_dielectric(cos_i, eta) + T, 1.0f, 2e-6f) << eta << " " << cos_i;
        }
}

TEST(Fresnel, ConductorWithoutExtinctionIsADielectric) {
    for (float eta : {1.2f, 1.5f, 2.4f})
        for (int i = 0; i <= 20; ++i) {
            const float c = i / 20.0f;
            EXPECT_NEAR(fresnel_conductor(c, eta, 0), fresnel_dielectric(c, eta), 2e-6f) << eta << " " << c;
        }
}

TEST(Fresnel, ConductorNormalIncidenceClosedForm) {
    for (const MeasuredMetal& m : measured_metals())
        for (int ch = 0; ch < 3; ++ch) {
            const float n = m.eta[ch], k = m.k[ch];
            const float expect = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
            EXPECT_NEAR(fresnel_conductor(1, n, k), expect, 2e-6f) << m.name;
            EXPECT_NEAR(fresnel_conductor_approx(1, n, k), expect, 2e-6f) << m.name; // exact at normal incidence
            EXPECT_NEAR(fresnel_conductor(0, n, k), 1.0f, 1e-6f);                    // grazing
        }
}

TEST(Fresnel, LectureConductorFormIsCloseForMetals) {
    // The lecture's closed form is the large |eta + ik| approximation: within 0.03 of the exact
    // value for every measured metal at every angle (docs/theory.md#fresnel gives the table).
    for (const MeasuredMetal& m : measured_metals())
        for (int ch = 0; ch < 3; ++ch)
            for (int i = 0; i <= 90; ++i) {
                const float c = std::cos(radians(static_cast<float>(i)));
                EXPECT_NEAR(fresnel_conductor_approx(c, m.eta[ch], m.k[ch]), fresnel_conductor(c, m.eta[ch], m.k[ch]),
                            0.03f)
                    << m.name << " channel " << ch << " angle " << i;
            }
    // For glass-like (small) indices it is far off: it is no dielectric formula.
    EXPECT_GT(std::abs(fresnel_conductor_approx(std::cos(radians(60)), 1.5f, 0) -
                       fresnel_dielectric(std::cos(radians(60)), 1.5f)),
              0.01f);
}

TEST(Fresnel, Schlick) {
    EXPECT_FLOAT_EQ(schlick_f0(1.5f), 0.04f);
    EXPECT_FLOAT_EQ(fresnel_schlick(1, 0.04f), 0.04f);
    EXPECT_FLOAT_EQ(fresnel_schlick(0, 0.04f), 1.0f);
    for (int i = 0; i <= 10; ++i) { // close to the exact curve for glass (Schlick 1994): within 0.04
        const float c = i / 10.0f;
        EXPECT_NEAR(fresnel_schlick(c, 0.04f), fresnel_dielectric(c, 1.5f), 0.04f);
    }
}

TEST(Fresnel, MaterialModes) {
    Material m;
    m.ior = 1.5f;
    m.fresnel = FresnelMode::none;
    EXPECT_EQ(fresnel_reflectance(m, 0.3f, true), (Rgb{1, 1, 1}));
    m.fresnel = FresnelMode::dielectric;
    EXPECT_NEAR(fresnel_reflectance(m, 1, true).x, 0.04f, 1e-7f);
    EXPECT_EQ(fresnel_reflectance(m, 0.2f, false).x, 1.0f); // TIR from inside
    m.fresnel = FresnelMode::schlick;
    EXPECT_NEAR(fresnel_reflectance(m, 1, true).y, 0.04f, 1e-7f);
    m.f0 = Rgb{0.9f, 0.5f, 0.1f};
    EXPECT_NEAR(fresnel_reflectance(m, 1, true).z, 0.1f, 1e-7f);
    EXPECT_EQ(fresnel_reflectance(m, 0.2f, false).x, 1.0f);
    m.fresnel = FresnelMode::conductor;
    m.eta = {0.2f, 0.4f, 1.4f};
    m.k = {3, 2.5f, 1.9f};
    EXPECT_FLOAT_EQ(fresnel_reflectance(m, 0.5f, true).y, fresnel_conductor(0.5f, 0.4f, 2.5f));
}

TEST(Metals, MeasuredMetalsByName) {
    for (const char* n : {"gold", "silver", "copper", "aluminium", "aluminum", "chromium", "Au", "cu", "BRASS"})
        EXPECT_NE(find_metal(n), nullptr) << n;
    EXPECT_EQ(find_metal("unobtainium"), nullptr);
    // Gold reflects red and green far more than blue at normal incidence; silver is nearly white.
    const MeasuredMetal* au = find_metal("gold");
    const float r = fresnel_conductor(1, au->eta.x, au->k.x), b = fresnel_conductor(1, au->eta.z, au->k.z);
    EXPECT_GT(r, 0.9f);
    EXPECT_LT(b, 0.45f);
    const MeasuredMetal* ag = find_metal("silver");
    EXPECT_GT(fresnel_conductor(1, ag->eta.z, ag->k.z), 0.9f);
}

TEST(Fresnel, WeightsTheHighlightWhenAsked) {
    Material m;
    m.model = ReflectionModel::blinn_phong;
    m.diffuse = {0, 0, 0};
    m.specular = {1, 1, 1};
    m.shininess = 10;
    m.fresnel = FresnelMode::dielectric;
    m.ior = 1.5f;
    const Light lights[] = {DirectionalLight{normalize(Vec3{-1, -1, 0}), {}}};
    const LightingEnvironment env{{}, lights, LightingEquation::lecture};
    const Vec3 n{0, 1, 0}, v = normalize(Vec3{-0.8f, 1, 0});
    const float plain = shade_terms(m, {}, n, v, env).specular.x;
    m.fresnel_specular = true;
    const Vec3 h = normalize(normalize(Vec3{1, 1, 0}) + v);
    EXPECT_NEAR(shade_terms(m, {}, n, v, env).specular.x, plain * fresnel_dielectric(dot(h, v), 1.5f), 1e-6f);
}

TEST(EnvironmentReflection, RasterizerMirrorSeesTheEnvironment) {
    Material m;
    m.reflection = {0.5f, 1, 1};
    m.fresnel = FresnelMode::dielectric;
    Environment e;
    e.color = {2, 2, 2};
    const Vec3 n{0, 0, 1}, v = normalize(Vec3{0, 0.6f, 0.8f});
    const Rgb r = environment_reflection(m, e, n, v);
    EXPECT_NEAR(r.x, 0.5f * fresnel_dielectric(0.8f, 1.5f) * 2, 1e-6f);
    EXPECT_NEAR(r.y, 1.0f * fresnel_dielectric(0.8f, 1.5f) * 2, 1e-6f);
    EXPECT_EQ(environment_reflection(m, Environment{}, n, v), (Rgb{0, 0, 0})); // no environment, nothing
}

TEST(Pbr, GgxDistributionIsNormalised) {
    // The projected microfacet area integrates to one: integral of D(h) (n.h) over the hemisphere.
    for (float alpha : {0.1f, 0.3f, 0.7f, 1.0f}) {
        double sum = 0;
        const int n = 4000;
        for (int i = 0; i < n; ++i) {
            const double theta = (i + 0.5) * (kPi / 2) / n;
            sum += ggx_distribution(static_cast<float>(std::cos(theta)), alpha) * std::cos(theta) * std::sin(theta) *
                   (kPi / 2) / n;
        }
        EXPECT_NEAR(2 * kPi * sum, 1.0, 2e-3) << alpha;
    }
}

TEST(Pbr, ClosedFormAtNormalIncidenceAndEnergyBound) {
    Material m;
    m.model = ReflectionModel::pbr;
    m.base_color = {0.9f, 0.6f, 0.3f};
    m.metallic = 1;
    m.roughness = 0.6f;
    const Light lights[] = {DirectionalLight{{0, -1, 0}, {}}};
    const LightingEnvironment env{{}, lights, LightingEquation::lecture};
    // l = v = n: D = 1 / (pi alpha^2), V = 1/4, F = F0 = base: specular = pi D V F0.
    const float alpha = 0.36f;
    const ShadingTerms t = shade_terms(m, {}, {0, 1, 0}, {0, 1, 0}, env);
    EXPECT_NEAR(t.specular.x, kPi * (1 / (kPi * alpha * alpha)) * 0.25f * 0.9f, 1e-4f);
    EXPECT_EQ(t.diffuse, (Rgb{0, 0, 0})); // a metal has no diffuse lobe
    // A dielectric: the diffuse lobe is (1 - F) base n.l, the lecture's Lambert term times 0.96 here.
    m.metallic = 0;
    const ShadingTerms d = shade_terms(m, {}, {0, 1, 0}, {0, 1, 0}, env);
    EXPECT_NEAR(d.diffuse.y, 0.6f * 0.96f, 1e-5f);
    // Directional albedo: (1/pi) times the integral of the terms over all light directions stays
    // below 1 (no energy is created) for a white surface, rough or smooth, dielectric or metal.
    for (float metallic : {0.0f, 1.0f})
        for (float rough : {0.2f, 0.5f, 1.0f}) {
            m.base_color = {1, 1, 1};
            m.metallic = metallic;
            m.roughness = rough;
            const Vec3 v = normalize(Vec3{0.5f, 1, 0});
            double albedo = 0;
            const int nt = 200, np = 100;
            for (int i = 0; i < nt; ++i)
                for (int j = 0; j < np; ++j) {
                    const float th = (i + 0.5f) * (kPi / 2) / nt, ph = (j + 0.5f) * 2 * kPi / np;
                    const Vec3 l{std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)};
                    const Light one[] = {DirectionalLight{-l, {}}};
                    const Rgb c = shade_terms(m, {}, {0, 1, 0}, v, {{}, one, LightingEquation::lecture}).total();
                    albedo += c.y * std::sin(th) * (kPi / 2 / nt) * (2 * kPi / np);
                }
            albedo /= kPi;
            EXPECT_LT(albedo, 1.0) << metallic << " " << rough;
            // Single-scattering GGX loses energy as it roughens (Kulla & Conty 2017): less is left
            // at roughness 1.
            EXPECT_GT(albedo, rough < 1 ? 0.5 : 0.25) << metallic << " " << rough;
        }
}
