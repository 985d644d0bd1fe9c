// Sampling against densities: every warp, distribution and BSDF sampler of the path tracer is
// checked with a chi-square goodness-of-fit test of its samples against its own pdf (integrated
// over the bins), the way pbrt-v4 and Mitsuba 3 test theirs; each BSDF's pdf integrates to the
// fraction of samples it returns, and each normalised lobe's albedo is <= 1 for every direction.
#include <gtest/gtest.h>

#include <functional>

#include "shade/bsdf.h"
#include "shade/light_sampling.h"
#include "shade/sampling.h"
#include "trace/lights.h"
#include "trace/sampling.h"

using namespace shade;

namespace {

// Upper-tail p-value of a chi-square statistic with k degrees of freedom (Wilson & Hilferty
// 1931 cube-root normal approximation; accurate to ~1e-3 for k >= 10).
double chi2_pvalue(double chi2, int k) {
    const double h = 2.0 / (9.0 * k);
    const double z = (std::cbrt(chi2 / k) - (1 - h)) / std::sqrt(h);
    return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// A direction sampler and its density, tested on a (cos theta, phi) grid over the whole sphere.
struct SphereTest {
    std::function<std::optional<Vec3>(Vec2, float)> sample; // (u, u_extra) -> direction or nothing
    std::function<double(Vec3)> pdf;
};

// Chi-square test of `t` with n samples on a 32 x 64 grid of (s, phi) in the frame of `centre`,
// where cos(angle to centre) = 1 - 2 s^2: bins shrink towards the centre, so peaked lobes are
// resolved. Bins with an expected count below 5 are pooled. Returns the p-value; also checks
// that the pdf integrates to the fraction of samples returned.
double sphere_chi2(const SphereTest& t, Vec3 centre = {0, 0, 1}, int n = 400000, std::uint64_t seed = 1) {
    constexpr int kS = 32, kP = 64, kSub = 16;
    const Frame frame(normalize(centre));
    std::vector<double> observed(kS * kP, 0), expected(kS * kP, 0);
    detail::Rng rng(seed, 0, 7);
    int returned = 0;
    for (int i = 0; i < n; ++i) {
        const Vec2 u{rng.uniform(), rng.uniform()};
        const auto d = t.sample(u, rng.uniform());
        if (!d) continue;
        ++returned;
        const Vec3 l = frame.to_local(*d);
        const float sv = std::sqrt(std::clamp((1 - l.z) / 2, 0.0f, 1.0f));
        const int bs = std::min(kS - 1, static_cast<int>(sv * kS));
        float phi = std::atan2(l.y, l.x);
        if (phi < 0) phi += 2 * kPi;
        const int bp = std::min(kP - 1, static_cast<int>(phi / (2 * kPi) * kP));
        observed[bs * kP + bp] += 1;
    }
    double integral = 0;
    for (int bs = 0; bs < kS; ++bs)
        for (int bp = 0; bp < kP; ++bp) {
            double sum = 0;
            for (int i = 0; i < kSub; ++i)
                for (int j = 0; j < kSub; ++j) {
                    const double sv = (bs + (i + 0.5) / kSub) / kS, phi = 2 * kPi * (bp + (j + 0.5) / kSub) / kP;
                    const double z = 1 - 2 * sv * sv, r = std::sqrt(std::max(0.0, 1 - z * z));
                    const Vec3 d = frame.to_world({static_cast<float>(r * std::cos(phi)),
                                                   static_cast<float>(r * std::sin(phi)), static_cast<float>(z)});
                    sum += t.pdf(d) * 4 * sv; // d(omega) = |dz/ds| ds dphi = 4 s ds dphi
                }
            const double p = sum / (kSub * kSub) * (1.0 / kS) * (2 * kPi / kP);
            integral += p;
            expected[bs * kP + bp] = p * n;
        }
    EXPECT_NEAR(integral, static_cast<double>(returned) / n, 0.01) << "pdf integral vs fraction of samples returned";
    double chi2 = 0, pool_o = 0, pool_e = 0;
    int dof = -1;
    for (int i = 0; i < kS * kP; ++i) {
        if (expected[i] < 5) {
            pool_o += observed[i];
            pool_e += expected[i];
            continue;
        }
        chi2 += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
        ++dof;
    }
    if (pool_e >= 5) {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        ++dof;
    } else {
        EXPECT_LT(pool_o, 20) << "samples where the pdf says there are none";
    }
    return dof > 0 ? chi2_pvalue(chi2, dof) : 1.0;
}

constexpr double kAlpha = 1e-4; // significance of each test

Material classic(ReflectionModel model, float kd, float ks, float shininess) {
    Material m;
    m.model = model;
    m.diffuse = {kd, kd, kd};
    m.specular = {ks, ks, ks};
    m.shininess = shininess;
    m.normalized = true;
    return m;
}
Material pbr(float base, float metallic, float roughness) {
    Material m;
    m.model = ReflectionModel::pbr;
    m.base_color = {base, base, base};
    m.metallic = metallic;
    m.roughness = roughness;
    return m;
}

// The BSDF for a wo at `theta` degrees from the normal +z.
SphereTest bsdf_test(const Material& m, float theta) {
    const Vec3 wo{std::sin(radians(theta)), 0, std::cos(radians(theta))};
    auto b = std::make_shared<Bsdf>(m, Vec3{0, 0, 1}, Vec3{0, 0, 1}, wo, true); // refers to m: keep m alive
    return {[b](Vec2 u, float ul) -> std::optional<Vec3> {
                const auto s = b->sample(ul, u);
                if (!s || s->delta) return std::nullopt;
                return s->wi;
            },
            [b](Vec3 wi) { return static_cast<double>(b->pdf(wi)); }};
}

} // namespace

TEST(SamplingChi2, Warps) {
    EXPECT_GT(sphere_chi2({[](Vec2 u, float) { return std::optional(sample_uniform_sphere(u)); },
                           [](Vec3) { return static_cast<double>(kUniformSpherePdf); }}),
              kAlpha);
    EXPECT_GT(sphere_chi2({[](Vec2 u, float) { return std::optional(sample_cosine_hemisphere(u)); },
                           [](Vec3 d) { return static_cast<double>(cosine_hemisphere_pdf(d.z)); }}),
              kAlpha);
    for (float cos_max : {0.875f, 0.5f, -0.125f}) // cone edges on bin edges (s = 8/32, 16/32, 24/32)
        EXPECT_GT(sphere_chi2({[=](Vec2 u, float) { return std::optional(sample_uniform_cone(u, cos_max)); },
                               [=](Vec3 d) { return d.z >= cos_max ? double(uniform_cone_pdf(cos_max)) : 0.0; }}),
                  kAlpha)
            << cos_max;
    for (float e : {0.0f, 1.0f, 10.0f, 100.0f, 1000.0f})
        EXPECT_GT(sphere_chi2({[=](Vec2 u, float) { return std::optional(sample_cosine_power(u, e)); },
                               [=](Vec3 d) { return static_cast<double>(cosine_power_pdf(d.z, e)); }}),
                  kAlpha)
            << e;
}

TEST(SamplingChi2, DiscAndTriangleAreUniform) {
    // Bin the disc and the triangle on a grid; uniform density means counts proportional to the
    // covered area of each cell (estimated on a fine sub-grid).
    detail::Rng rng(3, 0, 0);
    constexpr int kG = 16, kN = 200000;
    for (int shape = 0; shape < 2; ++shape) {
        std::vector<double> obs(kG * kG, 0);
        for (int i = 0; i < kN; ++i) {
            const Vec2 u{rng.uniform(), rng.uniform()};
            Vec2 p = shape == 0 ? sample_disc_concentric(u) : sample_triangle(u);
            if (shape == 0) p = (p + Vec2{1, 1}) * 0.5f; // disc to [0,1]^2
            ASSERT_TRUE(shape == 0 ? true : p.x + p.y <= 1.0f + 1e-6f);
            obs[std::min(kG - 1, int(p.y * kG)) * kG + std::min(kG - 1, int(p.x * kG))] += 1;
        }
        double chi2 = 0, total_area = shape == 0 ? kPi / 4 : 0.5;
        int dof = -1;
        for (int cy = 0; cy < kG; ++cy)
            for (int cx = 0; cx < kG; ++cx) {
                int inside = 0;
                for (int i = 0; i < 16; ++i)
                    for (int j = 0; j < 16; ++j) {
                        const double x = (cx + (j + 0.5) / 16) / kG, y = (cy + (i + 0.5) / 16) / kG;
                        inside +=
                            shape == 0 ? ((2 * x - 1) * (2 * x - 1) + (2 * y - 1) * (2 * y - 1) <= 1) : (x + y <= 1);
                    }
                const double e = kN * (inside / 256.0) / (kG * kG) / total_area;
                if (e < 5) continue;
                chi2 += (obs[cy * kG + cx] - e) * (obs[cy * kG + cx] - e) / e;
                ++dof;
            }
        EXPECT_GT(chi2_pvalue(chi2, dof), kAlpha) << (shape == 0 ? "disc" : "triangle");
    }
}

TEST(SamplingChi2, Distribution2DFollowsItsWeights) {
    const std::vector<float> w{0, 1, 2, 3, 4, 0, 0, 8, 1, 1, 1, 1};
    Distribution2D d(w, 4, 3);
    detail::Rng rng(5, 0, 0);
    std::vector<double> obs(12, 0);
    constexpr int kN = 100000;
    for (int i = 0; i < kN; ++i) {
        float pdf;
        const Vec2 p = d.sample({rng.uniform(), rng.uniform()}, pdf);
        const int cell = std::min(2, int(p.y * 3)) * 4 + std::min(3, int(p.x * 4));
        ASSERT_NEAR(pdf, d.pdf(p), 1e-3f * pdf);
        ASSERT_GT(w[cell], 0) << "sampled a cell of weight 0";
        obs[cell] += 1;
    }
    double chi2 = 0;
    int dof = -1;
    for (int c = 0; c < 12; ++c)
        if (w[c] > 0) {
            const double e = kN * w[c] / 22.0;
            chi2 += (obs[c] - e) * (obs[c] - e) / e;
            ++dof;
        }
    EXPECT_GT(chi2_pvalue(chi2, dof), kAlpha);
}

TEST(SamplingChi2, EveryBsdfSamplesItsPdf) {
    struct Case {
        const char* name;
        Material m;
    };
    const Case cases[] = {
        {"lambert", classic(ReflectionModel::lambert, 0.8f, 0, 1)},
        {"phong 1", classic(ReflectionModel::phong, 0, 1, 1)},
        {"phong 20", classic(ReflectionModel::phong, 0.3f, 0.5f, 20)},
        {"phong 300", classic(ReflectionModel::phong, 0, 1, 300)},
        {"blinn-phong 4", classic(ReflectionModel::blinn_phong, 0, 1, 4)},
        {"blinn-phong 64", classic(ReflectionModel::blinn_phong, 0.5f, 0.4f, 64)},
        {"pbr dielectric r0.5", pbr(0.8f, 0, 0.5f)},
        {"pbr metal r0.3", pbr(0.9f, 1, 0.3f)},
        {"pbr metal r0.9", pbr(0.9f, 1, 0.9f)},
        {"diffuse + glass",
         [] {
             Material m = classic(ReflectionModel::blinn_phong, 0.3f, 0.2f, 40);
             m.reflection = m.transmission = {0.5f, 0.5f, 0.5f};
             m.fresnel = FresnelMode::dielectric;
             return m;
         }()},
    };
    for (const Case& c : cases)
        for (float theta : {0.0f, 35.0f, 70.0f, 85.0f})
            for (bool lobe_centre : {false, true}) {
                // Binned around the normal and around the mirror direction, where the lobes peak.
                const Vec3 centre =
                    lobe_centre ? Vec3{-std::sin(radians(theta)), 0, std::cos(radians(theta))} : Vec3{0, 0, 1};
                EXPECT_GT(sphere_chi2(bsdf_test(c.m, theta), centre), kAlpha)
                    << c.name << " at " << theta << " degrees, centre " << lobe_centre;
            }
}

TEST(BsdfEnergy, NormalisedLobesNeverReflectMoreThanArrives) {
    // Directional albedo a(wo) = integral of f cos over the hemisphere, estimated as the mean of
    // f cos / pdf over the BSDF's own samples (whose pdf the chi-square tests check): ks at
    // normal incidence for the normalised lobes, <= 1 everywhere for all of them, 1 for Lambert.
    auto albedo = [](const Material& m, float theta) {
        const Vec3 wo{std::sin(radians(theta)), 0, std::cos(radians(theta))};
        const Bsdf b(m, {0, 0, 1}, {0, 0, 1}, wo, true);
        detail::Rng rng(17, 0, 0);
        constexpr int kN = 200000;
        double a = 0;
        for (int i = 0; i < kN; ++i)
            if (const auto s = b.sample(rng.uniform(), {rng.uniform(), rng.uniform()})) a += s->weight.y;
        return a / kN;
    };
    for (float e : {1.0f, 10.0f, 100.0f, 1000.0f}) {
        EXPECT_NEAR(albedo(classic(ReflectionModel::phong, 0, 1, e), 0), 1.0, 0.01) << e;
        EXPECT_NEAR(albedo(classic(ReflectionModel::blinn_phong, 0, 1, e), 0), 1.0, 0.02) << e;
        for (float theta : {0.0f, 30.0f, 60.0f, 80.0f, 89.0f}) {
            EXPECT_LE(albedo(classic(ReflectionModel::phong, 0, 1, e), theta), 1.01) << e << " " << theta;
            EXPECT_LE(albedo(classic(ReflectionModel::blinn_phong, 0, 1, e), theta), 1.01) << e << " " << theta;
            EXPECT_LE(albedo(classic(ReflectionModel::phong, 0.5f, 0.5f, e), theta), 1.01) << e << " " << theta;
        }
    }
    EXPECT_NEAR(albedo(classic(ReflectionModel::lambert, 1, 0, 1), 40), 1.0, 1e-3);
    for (float r : {0.1f, 0.5f, 1.0f})
        for (float theta : {0.0f, 45.0f, 80.0f, 88.0f}) {
            EXPECT_LE(albedo(pbr(1, 0, r), theta), 1.01) << r << " " << theta;
            EXPECT_LE(albedo(pbr(1, 1, r), theta), 1.01) << r << " " << theta;
        }
}

TEST(BsdfEnergy, OverfullClassicMaterialsAreScaledDown) {
    Material m = classic(ReflectionModel::blinn_phong, 0.8f, 0.6f, 20);
    EXPECT_NEAR(Bsdf::energy_scale(m), 1 / 1.4f, 1e-6);
    m.reflection = {0.5f, 0.5f, 0.5f}; // the delta lobe keeps its weight; the smooth ones share the rest
    EXPECT_NEAR(Bsdf::energy_scale(m), 0.5f / 1.4f, 1e-6);
    EXPECT_EQ(Bsdf::energy_scale(classic(ReflectionModel::phong, 0.5f, 0.5f, 20)), 1.0f);
}

TEST(BsdfDelta, GlassSplitsByFresnelAndMirrorReflects) {
    Material glass;
    glass.model = ReflectionModel::lambert;
    glass.diffuse = glass.specular = {0, 0, 0};
    glass.reflection = glass.transmission = {1, 1, 1};
    glass.fresnel = FresnelMode::dielectric;
    glass.ior = 1.5f;
    const Vec3 wo = normalize(Vec3{0.6f, 0, 0.8f});
    const Bsdf b(glass, {0, 0, 1}, {0, 0, 1}, wo, true);
    EXPECT_FALSE(b.has_smooth());
    const float f = fresnel_dielectric(0.8f, 1.5f);
    // u_lobe below F picks the mirror (weight F / F = 1), above it the refraction.
    const auto r = b.sample(f * 0.5f, {0.5f, 0.5f});
    ASSERT_TRUE(r && r->delta && !r->transmission);
    EXPECT_NEAR(r->wi.x, -0.6f, 1e-6);
    EXPECT_NEAR(r->weight.x, 1.0f, 1e-5);
    const auto t = b.sample(f + (1 - f) * 0.5f, {0.5f, 0.5f});
    ASSERT_TRUE(t && t->delta && t->transmission);
    EXPECT_NEAR(std::sqrt(t->wi.x * t->wi.x + t->wi.y * t->wi.y) * 1.5f, 0.6f, 1e-5); // Snell
    EXPECT_NEAR(t->weight.x, 1.0f, 1e-5);
}

TEST(LightSampling, EnvironmentImportanceSamplingHasTheUniformMean) {
    // E = integral of L(w) max(w.n, 0) over the sphere, for a synthetic map with a small bright
    // sun: importance sampling and uniform sampling agree; the importance pdf matches its
    // samples (chi-square).
    auto img = std::make_shared<EnvironmentImage>();
    img->width = 64;
    img->height = 32;
    img->texels.assign(64 * 32, Rgb{0.2f, 0.3f, 0.5f});
    for (int y = 6; y < 9; ++y)
        for (int x = 40; x < 43; ++x) img->texels[y * 64 + x] = {400, 380, 300};
    Environment env;
    env.image = img;
    env.rotation = radians(30);
    const detail::EnvironmentLight light(env);
    for (Vec3 n : {Vec3{0, 1, 0}, normalize(Vec3{1, 1, 0}), Vec3{0, 0, -1}}) {
        detail::Rng rng(11, 0, 0);
        double is = 0, uni = 0;
        constexpr int kN = 400000;
        for (int i = 0; i < kN; ++i) {
            float pdf;
            const Vec3 d = light.sample({rng.uniform(), rng.uniform()}, pdf);
            if (pdf > 0) is += luminance(light.radiance(d)) * std::max(dot(d, n), 0.0f) / pdf;
            const Vec3 e = sample_uniform_sphere({rng.uniform(), rng.uniform()});
            uni += luminance(light.radiance(e)) * std::max(dot(e, n), 0.0f) / kUniformSpherePdf;
        }
        is /= kN;
        uni /= kN;
        EXPECT_NEAR(is, uni, 0.03 * uni) << n.x << " " << n.y << " " << n.z;
    }
    // The pdf integrates to 1 over the sphere, and it is the density its samples report.
    detail::Rng rng(12, 0, 0);
    double integral = 0;
    int mismatched = 0; // a direction on a texel border may round into the neighbouring texel
    constexpr int kN = 400000;
    for (int i = 0; i < kN; ++i) {
        integral += light.pdf(sample_uniform_sphere({rng.uniform(), rng.uniform()})) / kUniformSpherePdf;
        float pdf;
        const Vec3 d = light.sample({rng.uniform(), rng.uniform()}, pdf);
        mismatched += std::abs(light.pdf(d) - pdf) > 1e-3f * pdf;
    }
    EXPECT_NEAR(integral / kN, 1.0, 0.02);
    EXPECT_LT(mismatched, kN / 1000);
}

TEST(LightSampling, AreaLightPdfsIntegrateToTheSolidAngle) {
    // E[1 / pdf] over a light's samples is the solid angle it subtends: for a triangle the
    // closed form of Van Oosterom & Strackee (1983), for a sphere 2 pi (1 - sqrt(1 - r^2/d^2)),
    // for a non-uniformly scaled sphere the fraction of uniform directions that hit it. The pdf
    // function agrees with the density each sample reports.
    const Vec3 p{0.1f, 0.2f, 0.3f};
    const Vec3 a{-1, 2, -1}, b{2, 2, 0}, c{0, 3, 2};
    const EmissiveTriangle tri{a, b, c, normalize(cross(b - a, c - a)), 0.5f * length(cross(b - a, c - a))};
    const Vec3 ra = a - p, rb = b - p, rc = c - p;
    const double la = length(ra), lb = length(rb), lc = length(rc);
    const double omega_tri =
        2 * std::abs(std::atan2(double(dot(ra, cross(rb, rc))),
                                la * lb * lc + dot(ra, rb) * lc + dot(ra, rc) * lb + dot(rb, rc) * la));
    EmissiveSphere round;
    round.radius = 0.7f;
    round.world_from_object = translate({1, -2.5f, 0.5f});
    EmissiveSphere squashed = round;
    squashed.world_from_object = translate({0.5f, -3, 1}) * scale({1, 2, 0.5f});
    for (EmissiveSphere* s : {&round, &squashed}) {
        s->object_from_world = inverse(s->world_from_object);
        s->normal_from_object = transpose(s->object_from_world);
    }
    const double d_round = length(Vec3{1, -2.5f, 0.5f} - p);
    const double omega_round = 2 * kPi * (1 - std::sqrt(1 - 0.49 / (d_round * d_round)));
    // The squashed sphere's solid angle by brute force: uniform directions that hit it.
    detail::Rng rng(21, 0, 0);
    constexpr int kN = 400000;
    int hits = 0;
    for (int i = 0; i < kN; ++i) {
        const Vec3 d = sample_uniform_sphere({rng.uniform(), rng.uniform()});
        const Vec3 o = transform_point(squashed.object_from_world, p),
                   v = transform_vector(squashed.object_from_world, d);
        const double qa = dot(v, v), qb = dot(o, v), qc = dot(o, o) - 0.49;
        hits += qb * qb - qa * qc >= 0 && qb < 0;
    }
    const double omega_squashed = 4 * kPi * hits / kN;
    double inv_tri = 0, inv_round = 0, inv_squashed = 0;
    for (int i = 0; i < kN; ++i) {
        const Vec2 u{rng.uniform(), rng.uniform()};
        const LightSample st = sample_emissive_triangle(tri, p, u);
        inv_tri += 1 / st.pdf;
        EXPECT_NEAR(emissive_triangle_pdf(tri, p, st.point), st.pdf, 1e-3f * st.pdf);
        const LightSample sr = sample_emissive_sphere(round, p, u);
        inv_round += sr.pdf > 0 ? 1 / sr.pdf : 0;
        const LightSample sq = sample_emissive_sphere(squashed, p, u);
        inv_squashed += sq.pdf > 0 ? 1 / sq.pdf : 0;
        if (sq.pdf > 0 && sq.pdf < 1e3f)
            EXPECT_NEAR(emissive_sphere_pdf(squashed, p, sq.point), sq.pdf, 1e-3f * sq.pdf);
    }
    EXPECT_NEAR(inv_tri / kN, omega_tri, 0.01 * omega_tri);
    EXPECT_NEAR(inv_round / kN, omega_round, 0.01 * omega_round);
    EXPECT_NEAR(inv_squashed / kN, omega_squashed, 0.02 * omega_squashed);
}

TEST(SobolSampler, PrefixesAreStratifiedAndStreamsDiffer) {
    // The first 2^k samples of a dimension pair put exactly one point in each of the 2^k cells of
    // every elementary interval of shape 2^a x 2^(k-a) ((0, 2)-sequence, kept by Owen scrambling).
    for (int k : {4, 6}) {
        const int n = 1 << k;
        for (int a = 0; a <= k; ++a) {
            std::vector<int> cells(n, 0);
            for (int s = 0; s < n; ++s) {
                detail::SobolSampler sampler(12345, static_cast<std::uint32_t>(s), 9);
                sampler.next2();
                const Vec2 u = sampler.next2(); // the second pair
                const int cx = static_cast<int>(u.x * (1 << a)), cy = static_cast<int>(u.y * (1 << (k - a)));
                ++cells[cy * (1 << a) + cx];
            }
            for (int c : cells) ASSERT_EQ(c, 1) << "k " << k << " a " << a;
        }
    }
    detail::SobolSampler a(1, 0, 0), b(2, 0, 0);
    EXPECT_NE(a.next2().x, b.next2().x);
}
