// The shading core against the lecture's formulas and the OpenGL 2.1 spec (section 2.14.1),
// each computed here independently by hand.
#include <gtest/gtest.h>

#include "test_util.h"

#include "shade/shading.h"

using namespace shade;

using test::expect_near;

TEST(Reflect, MirrorDirectionIdentities) {
    const Vec3 n{0, 1, 0};
    const Vec3 i = normalize(Vec3{1, 2, 0.5f});
    const Vec3 r = reflect(i, n);
    EXPECT_NEAR(length(r), 1.0f, 1e-6f);           // keeps length
    EXPECT_NEAR(dot(r, n), dot(i, n), 1e-6f);      // equal angles to the normal
    EXPECT_NEAR(dot(cross(i, n), r), 0.0f, 1e-6f); // r lies in the plane of i and n
    expect_near(reflect(r, n), i);                 // an involution
    expect_near(r, {-i.x, i.y, -i.z});
}

TEST(Attenuation, InverseSquareAndGeneralForm) {
    EXPECT_FLOAT_EQ(distance_attenuation({}, 2), 0.25f); // default 1/d^2
    EXPECT_FLOAT_EQ(distance_attenuation({1, 0.5f, 0.25f}, 2), 1.0f / (1 + 1 + 1));
    EXPECT_FLOAT_EQ(distance_attenuation({1, 0, 0}, 100), 1.0f);
    EXPECT_EQ(distance_attenuation({0, 0, 0}, 1), 0.0f); // invalid never adds light
}

TEST(Spot, ZeroOutsideCutoffAndCosPowerInside) {
    const float cos_cut = std::cos(radians(30));
    EXPECT_EQ(spot_factor(std::cos(radians(31)), cos_cut, 2), 0.0f);
    EXPECT_FLOAT_EQ(spot_factor(std::cos(radians(20)), cos_cut, 2), std::pow(std::cos(radians(20)), 2.0f));
    EXPECT_FLOAT_EQ(spot_factor(1, cos_cut, 10), 1.0f);
    EXPECT_GT(spot_factor(cos_cut, cos_cut, 1), 0.0f); // theta_s <= theta_u is inside
}

TEST(Lobes, LambertPhongBlinnByHand) {
    const Vec3 n{0, 0, 1};
    const Vec3 l = normalize(Vec3{1, 0, 1});  // 45 degrees
    const Vec3 v = normalize(Vec3{-1, 0, 2}); // not the mirror direction
    EXPECT_NEAR(lambert(n, l), std::cos(radians(45)), 1e-6f);
    EXPECT_EQ(lambert(n, -l), 0.0f);
    // Phong: r = mirror of l = (-1, 0, 1)/sqrt2; r.v by hand.
    const float rv = (1 + 2) / (std::sqrt(2.0f) * std::sqrt(5.0f));
    EXPECT_NEAR(phong_lobe(n, l, v, 10), std::pow(rv, 10.0f), 1e-6f);
    // Blinn: h = (l + v)/|l + v|, lobe (n.h)^a.
    const Vec3 h = normalize(l + v);
    EXPECT_NEAR(blinn_phong_lobe(n, l, v, 10), std::pow(h.z, 10.0f), 1e-6f);
    // At the mirror direction both lobes are 1.
    EXPECT_NEAR(phong_lobe(n, l, reflect(l, n), 50), 1.0f, 1e-5f);
    EXPECT_NEAR(blinn_phong_lobe(n, l, reflect(l, n), 50), 1.0f, 1e-5f);
    // Opposite l and v: undefined half vector gives no highlight.
    EXPECT_EQ(blinn_phong_lobe(n, l, -l, 4), 0.0f);
}

TEST(Lobes, BlinnHalfAngleRelation) {
    // Coplanar vectors: the angle between n and h is half the angle between r and v (the
    // lecture's 2 psi = phi), so (n.h)^(4a) ~ (r.v)^a near the highlight.
    const Vec3 n{0, 0, 1};
    const Vec3 l = normalize(Vec3{std::sin(0.4f), 0, std::cos(0.4f)});
    const Vec3 v = normalize(Vec3{-std::sin(0.5f), 0, std::cos(0.5f)});
    const float phi = std::acos(dot(reflect(l, n), v));
    const float psi = std::acos(dot(n, normalize(l + v)));
    EXPECT_NEAR(2 * psi, phi, 1e-5f);
}

TEST(Lights, DirectionalDoesNotAttenuate) {
    const Light d = DirectionalLight{{0, -1, 0}, {}};
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1e4f, -3e3f, 7}}) {
        const LightIncidence inc = light_incidence(d, p);
        EXPECT_EQ(inc.attenuation, 1.0f);
        EXPECT_EQ(inc.spot, 1.0f);
        expect_near(inc.l, {0, 1, 0});
    }
}

TEST(Lights, PointIncidence) {
    const Light pt = PointLight{{0, 3, 4}, {}, {}};
    const LightIncidence inc = light_incidence(pt, {0, 0, 0});
    EXPECT_FLOAT_EQ(inc.distance, 5);
    EXPECT_FLOAT_EQ(inc.attenuation, 1.0f / 25);
    expect_near(inc.l, {0, 0.6f, 0.8f});
}

TEST(Lights, SpotConeFadeIsKhrLightsPunctualsReferenceFormula) {
    // KHR_lights_punctual: lightAngleScale = 1 / max(0.001, cos(inner) - cos(outer)),
    // lightAngleOffset = -cos(outer) * lightAngleScale, a = saturate(cd * scale + offset), a^2.
    SpotLight s;
    s.position = {0, 10, 0};
    s.direction = {0, -1, 0};
    s.cutoff = radians(40);
    s.inner_cutoff = radians(15);
    const Light l = s;
    const double scale = 1 / std::max(0.001, std::cos(15.0 * kPi / 180) - std::cos(40.0 * kPi / 180));
    const double offset = -std::cos(40.0 * kPi / 180) * scale;
    for (double deg = 0; deg <= 60; deg += 2.5) {
        const double cd = std::cos(deg * kPi / 180);
        const double a = std::clamp(cd * scale + offset, 0.0, 1.0);
        const float x = 10 * static_cast<float>(std::tan(deg * kPi / 180));
        EXPECT_NEAR(light_incidence(l, {x, 0, 0}).spot, a * a, 1e-5) << deg << " degrees";
    }
    EXPECT_EQ(light_incidence(l, {0, 0, 0}).spot, 1.0f);                             // inside the inner cone
    EXPECT_EQ(light_incidence(l, {10 * std::tan(radians(41.0f)), 0, 0}).spot, 0.0f); // outside the outer
    // Inner = outer: a hard edge (the 0.001 guard in cos), 1 two degrees inside.
    EXPECT_NEAR(spot_cone_fade(std::cos(radians(28.0f)), std::cos(radians(30.0f)), std::cos(radians(30.0f))), 1.0f,
                1e-6f);
    // The exponent still multiplies (a scene file may give both).
    s.exponent = 3;
    const float x = 10 * std::tan(radians(25.0f));
    const float fade = spot_cone_fade(std::cos(radians(25.0f)), std::cos(radians(15.0f)), std::cos(radians(40.0f)));
    EXPECT_NEAR(light_incidence(Light{s}, {x, 0, 0}).spot, fade * std::pow(std::cos(radians(25.0f)), 3.0f), 1e-5f);
}

TEST(Lights, SpotIncidenceUsesAngleToAxis) {
    SpotLight s;
    s.position = {0, 10, 0};
    s.direction = {0, -1, 0};
    s.cutoff = radians(30);
    s.exponent = 4;
    const Light l = s;
    // A point at 20 degrees off the axis, distance 10 / cos 20.
    const float x = 10 * std::tan(radians(20));
    const LightIncidence inc = light_incidence(l, {x, 0, 0});
    EXPECT_NEAR(inc.spot, std::pow(std::cos(radians(20)), 4.0f), 1e-5f);
    EXPECT_EQ(light_incidence(l, {10 * std::tan(radians(31)), 0, 0}).spot, 0.0f);
}

namespace {
// The lecture's equation at one point, written out from the slides for one point light.
Rgb lecture_by_hand(const Material& m, Rgb La, const PointLight& pl, Vec3 p, Vec3 n, Vec3 v) {
    const Vec3 d = pl.position - p;
    const float dist = length(d);
    const Vec3 l = d / dist;
    const float f =
        1 / (pl.attenuation.constant + pl.attenuation.linear * dist + pl.attenuation.quadratic * dist * dist);
    const float nl = std::max(dot(n, l), 0.0f);
    const Vec3 r = 2 * dot(l, n) * n - l;
    const float spec = nl > 0 ? std::pow(std::max(dot(r, v), 0.0f), m.shininess) : 0;
    return m.emission + m.ambient * La + m.ambient * pl.color.ambient +
           f * (m.diffuse * pl.color.diffuse * nl + m.specular * pl.color.specular * spec);
}
} // namespace

TEST(LightingEquation, LectureMatchesTheSlides) {
    Material m;
    m.model = ReflectionModel::phong;
    m.emission = {0.01f, 0.02f, 0.03f};
    m.ambient = {0.2f, 0.3f, 0.4f};
    m.diffuse = {0.5f, 0.6f, 0.7f};
    m.specular = {0.9f, 0.8f, 0.7f};
    m.shininess = 20;
    PointLight pl;
    pl.position = {1, 2, 3};
    pl.attenuation = {0.5f, 0.1f, 0.05f};
    pl.color = {{0.1f, 0.1f, 0.2f}, {1, 0.9f, 0.8f}, {0.7f, 0.8f, 0.9f}};
    const Light lights[] = {pl};
    const Rgb La{0.05f, 0.06f, 0.07f};
    const LightingEnvironment env{La, lights, LightingEquation::lecture};
    const Vec3 p{0.1f, 0, 0.2f}, n{0, 1, 0};
    const Vec3 l = normalize(pl.position - p);
    const Vec3 v = normalize(reflect(l, n) + Vec3{0.05f, 0, -0.03f}); // near the highlight
    expect_near(surface_color(m, p, n, v, env), lecture_by_hand(m, La, pl, p, n, v));
    const ShadingTerms t = shade_terms(m, p, n, v, env);
    expect_near(t.emission, m.emission);
    EXPECT_GT(t.specular.x, 0.0f);
}

namespace {
// OpenGL 2.1 section 2.14.1, equation for c (front colour), one positional spot light, local
// viewer, written from the spec's notation: att * spot * (a_cm a_cli + (n . VP) d_cm d_cli +
// f (n . h)^s s_cm s_cli), with "." the clamped dot product.
Rgb opengl_by_hand(const Material& m, Rgb a_cs, const SpotLight& s, Vec3 V, Vec3 n, Vec3 eye) {
    const Vec3 VP = normalize(s.position - V);
    const float d = length(s.position - V);
    const float att = 1 / (s.attenuation.constant + s.attenuation.linear * d + s.attenuation.quadratic * d * d);
    const float PVs = dot(-VP, s.direction);
    const float spot = PVs >= std::cos(s.cutoff) ? std::pow(std::max(PVs, 0.0f), s.exponent) : 0.0f;
    const float nVP = std::max(dot(n, VP), 0.0f);
    const float f = nVP != 0 ? 1.0f : 0.0f;
    const Vec3 h = normalize(VP + normalize(eye - V));
    const float nh = std::max(dot(n, h), 0.0f);
    return m.emission + m.ambient * a_cs +
           att * spot *
               (m.ambient * s.color.ambient + nVP * m.diffuse * s.color.diffuse +
                f * std::pow(nh, m.shininess) * m.specular * s.color.specular);
}
} // namespace

TEST(LightingEquation, OpenGLMatchesSpecSection2_14_1) {
    Material m;
    m.model = ReflectionModel::blinn_phong;
    m.emission = {0.0f, 0.01f, 0.0f};
    m.ambient = {0.2f, 0.2f, 0.2f};
    m.diffuse = {0.8f, 0.5f, 0.3f};
    m.specular = {1, 1, 1};
    m.shininess = 30;
    SpotLight s;
    s.position = {0, 4, 1};
    s.direction = normalize(Vec3{0, -1, -0.2f});
    s.cutoff = radians(40);
    s.exponent = 3;
    s.attenuation = {1, 0.1f, 0.02f};
    s.color = {{0.3f, 0.2f, 0.1f}, {1, 1, 1}, {1, 1, 1}};
    const Light lights[] = {s};
    const Rgb a_cs{0.2f, 0.2f, 0.2f};
    const LightingEnvironment env{a_cs, lights, LightingEquation::opengl};
    const Vec3 eye{2, 3, 5};
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{0.3f, 0, -0.4f}, Vec3{3.5f, 0, 0}}) {
        const Vec3 n{0, 1, 0};
        expect_near(surface_color(m, p, n, normalize(eye - p), env), opengl_by_hand(m, a_cs, s, p, n, eye));
    }
}

TEST(LightingEquation, PerLightAmbientPlacementDiffers) {
    // Outside the spot's cone: OpenGL's per-light ambient vanishes with the spot factor,
    // the lecture's does not.
    Material m;
    m.ambient = {1, 1, 1};
    SpotLight s;
    s.position = {0, 1, 0};
    s.direction = {0, -1, 0};
    s.cutoff = radians(10);
    s.color.ambient = {0.25f, 0.25f, 0.25f};
    const Light lights[] = {s};
    const Vec3 p{5, 0, 0}, n{0, 1, 0}, v{0, 1, 0};
    EXPECT_NEAR(surface_color(m, p, n, v, {{}, lights, LightingEquation::lecture}).x, 0.25f, 1e-6f);
    EXPECT_EQ(surface_color(m, p, n, v, {{}, lights, LightingEquation::opengl}).x, 0.0f);
}

TEST(LightingEquation, NoSpecularBehindTheSurface) {
    // Light below the surface, viewer in the mirror direction of its reflection: a naive
    // (r.v)^a would light it; both equations give 0 since n.l <= 0.
    Material m;
    m.model = ReflectionModel::phong;
    m.diffuse = {0, 0, 0};
    m.specular = {1, 1, 1};
    m.shininess = 2;
    const Light lights[] = {DirectionalLight{normalize(Vec3{1, 1, 0}), {}}}; // travels upwards
    const Vec3 n{0, 1, 0};
    const Vec3 v = normalize(Vec3{-1, -1, 0}); // r of l=(-1,-1,0)/sqrt2 is (1,-1,0)/sqrt2; pick v on it
    for (auto eq : {LightingEquation::lecture, LightingEquation::opengl}) {
        expect_near(surface_color(m, {}, n, v, {{}, lights, eq}), {0, 0, 0});
        expect_near(surface_color(m, {}, n, normalize(Vec3{1, -1, 0}), {{}, lights, eq}), {0, 0, 0});
    }
}

TEST(LightingEquation, LambertModelHasNoSpecular) {
    Material m;
    m.model = ReflectionModel::lambert;
    m.specular = {1, 1, 1};
    const Light lights[] = {DirectionalLight{{0, -1, 0}, {}}};
    const ShadingTerms t = shade_terms(m, {}, {0, 1, 0}, {0, 1, 0}, {{}, lights, LightingEquation::lecture});
    expect_near(t.specular, {0, 0, 0});
    expect_near(t.diffuse, m.diffuse);
}
