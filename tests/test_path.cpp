// The path tracer against closed forms and the other renderers: white furnaces, the closed
// emissive sphere's geometric series, light-only = BSDF-only = MIS, max depth 0 = rasterizer =
// Whitted tracer under the lecture's lights (the unit convention), error falling as 1/sqrt(N),
// thread-count and pass-split independence, front-side emission, the thin lens.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "shade/path.h"
#include "shade/raster.h"
#include "shade/trace.h"
#include "test_util.h"

using namespace shade;
using namespace shade::test;

namespace {
RenderOptions opts(int w, int h, int spp) {
    RenderOptions o;
    o.width = w;
    o.height = h;
    o.spp = spp;
    o.renderer = Renderer::path;
    o.max_depth = 16;
    return o;
}
// Mean and max |x - expected| over the covered pixels' channels.
struct Stats {
    double mean = 0, max_dev = 0;
    int n = 0;
};
Stats over_covered(const Film& f, float expected) {
    Stats s;
    for (std::size_t i = 0; i < f.pixels.size(); ++i) {
        if (!f.alpha.empty() && f.alpha[i] < 1) continue;
        for (int c = 0; c < 3; ++c) {
            s.mean += f.pixels[i][c];
            s.max_dev = std::max(s.max_dev, std::abs(static_cast<double>(f.pixels[i][c]) - expected));
            ++s.n;
        }
    }
    s.mean /= std::max(s.n, 1);
    return s;
}
// An open box of five emissive-free Lambert walls with an emissive square in the ceiling, a
// glossy sphere and a matte box inside: a small Cornell box built by hand.
Scene little_box(float spec_exponent = 30) {
    Scene s;
    s.camera.position = {0, 1, 3.2f};
    s.camera.look_at = {0, 1, 0};
    s.camera.fov = radians(50);
    const std::uint32_t white = add_material(s, lambert(0.7f));
    Material red = lambert(0.6f);
    red.diffuse = {0.6f, 0.1f, 0.1f};
    const std::uint32_t r = add_material(s, red);
    Material glossy = lambert(0.3f);
    glossy.model = ReflectionModel::blinn_phong;
    glossy.specular = {0.5f, 0.5f, 0.5f};
    glossy.shininess = spec_exponent;
    const std::uint32_t g = add_material(s, glossy);
    Material light = black();
    light.emission = {6, 6, 6};
    const std::uint32_t l = add_material(s, light);
    add_object(s, make_plane(2), white, translate({0, 0, 0}));                               // floor
    add_object(s, make_plane(2), white, translate({0, 2, 0}) * rotate(kPi, {1, 0, 0}));      // ceiling
    add_object(s, make_plane(2), white, translate({0, 1, -1}) * rotate(kPi / 2, {1, 0, 0})); // back
    add_object(s, make_plane(2), r, translate({-1, 1, 0}) * rotate(-kPi / 2, {0, 0, 1}));    // left
    add_object(s, make_plane(2), white, translate({1, 1, 0}) * rotate(kPi / 2, {0, 0, 1}));  // right
    add_object(s, make_plane(0.6f), l, translate({0, 1.999f, 0}) * rotate(kPi, {1, 0, 0}));  // light
    add_object(s, make_sphere(0.35f, 24), g, translate({-0.35f, 0.35f, -0.2f}), 0.35f);
    add_object(s, make_box({0.5f, 0.7f, 0.5f}), white, translate({0.4f, 0.35f, 0.1f}) * rotate(0.4f, {0, 1, 0}));
    return s;
}
double rmse(const Film& a, const Film& b) {
    double e = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) e += std::pow(double(a.pixels[i][c]) - double(b.pixels[i][c]), 2);
    return std::sqrt(e / (3.0 * a.pixels.size()));
}
// Mean over k x k blocks (comparing noisy renders by region).
std::vector<double> blocks(const Film& f, int k) {
    std::vector<double> out;
    for (int by = 0; by + k <= f.height; by += k)
        for (int bx = 0; bx + k <= f.width; bx += k) {
            double s = 0;
            for (int y = by; y < by + k; ++y)
                for (int x = bx; x < bx + k; ++x) s += luminance(f.at(x, y));
            out.push_back(s / (k * k));
        }
    return out;
}
} // namespace

TEST(PathFurnace, WhiteLambertSphereInAUniformEnvironmentIsWhite) {
    // Albedo 1, environment radiance 1: every path ends in the environment with weight 1, so
    // every pixel is 1 (the sphere vanishes). BSDF sampling alone is exact for a convex object;
    // MIS and light sampling are exact in expectation.
    Scene s;
    s.camera.position = {0, 0, 4};
    s.environment.color = {1, 1, 1};
    add_object(s, make_sphere(1, 16), add_material(s, lambert(1)), {}, 1.0f);
    for (PathSampling ps : {PathSampling::bsdf, PathSampling::mis, PathSampling::light}) {
        RenderOptions o = opts(24, 24, ps == PathSampling::bsdf ? 4 : 512);
        o.path_sampling = ps;
        o.max_depth = 1024;
        const Film f = render_path(s, o);
        Stats st = over_covered(f, 1);
        ASSERT_GT(st.n, 100);
        EXPECT_NEAR(st.mean, 1.0, 0.005) << kPathSamplingNames[int(ps)];
        EXPECT_LT(st.max_dev, ps == PathSampling::bsdf ? 1e-5 : 0.05) << kPathSamplingNames[int(ps)];
    }
}

TEST(PathFurnace, NormalisedAndPbrMaterialsNeverExceedOne) {
    // In the furnace a convex object shows its directional albedo, which is <= 1 for every
    // energy-conserving BSDF (and < 1 where a lobe leaves the hemisphere).
    std::vector<Material> ms;
    for (float e : {1.0f, 10.0f, 100.0f}) {
        for (ReflectionModel model : {ReflectionModel::phong, ReflectionModel::blinn_phong}) {
            Material m = black();
            m.model = model;
            m.diffuse = {0.5f, 0.5f, 0.5f};
            m.specular = {0.5f, 0.5f, 0.5f};
            m.shininess = e;
            ms.push_back(m);
            m.diffuse = {0, 0, 0};
            m.specular = {1, 1, 1};
            ms.push_back(m);
        }
    }
    for (float r : {0.05f, 0.4f, 1.0f})
        for (float metal : {0.0f, 1.0f}) {
            Material m = black();
            m.model = ReflectionModel::pbr;
            m.base_color = {1, 1, 1};
            m.roughness = r;
            m.metallic = metal;
            ms.push_back(m);
        }
    for (const Material& m : ms) {
        Scene s;
        s.camera.position = {0, 0, 4};
        s.environment.color = {1, 1, 1};
        add_object(s, make_sphere(1, 16), add_material(s, m), {}, 1.0f);
        RenderOptions o = opts(16, 16, 256);
        o.path_sampling = PathSampling::bsdf;
        PathTracer pt(s, o);
        pt.render_pass(o.spp);
        const Film f = pt.film();
        const ValueImage var = pt.variance();
        const Stats st = over_covered(f, 0);
        ASSERT_GT(st.n, 50);
        // Every pixel's mean is within 4 standard errors of a value <= 1.
        for (std::size_t i = 0; i < f.pixels.size(); ++i)
            if (f.alpha[i] == 1)
                for (int c = 0; c < 3; ++c)
                    ASSERT_LE(f.pixels[i][c] - 4 * std::sqrt(var.values[3 * i + c]), 1.0f)
                        << int(m.model) << " " << m.shininess << " " << m.roughness;
        EXPECT_LE(st.mean, 1.0 + 1e-3) << int(m.model) << " " << m.shininess << " " << m.roughness;
    }
}

TEST(PathClosedSphere, GeometricSeriesAtEachDepthAndWithRussianRoulette) {
    // Inside a closed sphere that emits Le from both sides and reflects with Lambert albedo rho,
    // every bounce adds rho times the previous term: paths with up to d + 1 scattering events
    // (max depth d = bounces after the primary hit) give Le (1 - rho^(d+2)) / (1 - rho); Russian
    // roulette with unlimited depth gives Le / (1 - rho).
    const float le = 1, rho = 0.5f;
    Scene s;
    s.camera.position = {0, 0, 0};
    s.camera.look_at = {0, 0, -1};
    Material m = lambert(rho);
    m.emission = {le, le, le};
    m.two_sided_emission = true;
    add_object(s, make_sphere(1, 16), add_material(s, m), {}, 1.0f);
    for (int d : {0, 1, 3}) {
        RenderOptions o = opts(8, 8, 1024);
        o.max_depth = d;
        o.russian_roulette = false;
        const Stats st = over_covered(render_path(s, o), 0);
        EXPECT_NEAR(st.mean, le * (1 - std::pow(rho, d + 2)) / (1 - rho), 0.005) << "depth " << d;
    }
    RenderOptions o = opts(8, 8, 2048);
    o.max_depth = 1024;
    const Stats st = over_covered(render_path(s, o), 0);
    EXPECT_NEAR(st.mean, le / (1 - rho), 0.01);
}

TEST(PathEstimators, LightOnlyBsdfOnlyAndMisAgree) {
    const Scene s = little_box();
    RenderOptions o = opts(32, 32, 1024);
    o.max_depth = 3;
    Film f[3];
    for (int i = 0; i < 3; ++i) {
        o.path_sampling = static_cast<PathSampling>(i);
        f[i] = render_path(s, o);
    }
    const auto mis = blocks(f[0], 8), light = blocks(f[1], 8), bsdf = blocks(f[2], 8);
    double mean = 0;
    for (double v : mis) mean += v / mis.size();
    ASSERT_GT(mean, 0.05);
    for (std::size_t i = 0; i < mis.size(); ++i) {
        EXPECT_NEAR(light[i], mis[i], 0.03 * mis[i] + 0.01 * mean) << "block " << i;
        EXPECT_NEAR(bsdf[i], mis[i], 0.05 * mis[i] + 0.02 * mean) << "block " << i;
    }
    // MIS is the least noisy of the three.
    const Film ref = render_path(s, [&] {
        RenderOptions r = o;
        r.path_sampling = PathSampling::mis;
        r.spp = 4096;
        r.seed = 99;
        return r;
    }());
    EXPECT_LT(rmse(f[0], ref), rmse(f[2], ref));
}

TEST(PathUnits, DepthZeroEqualsTheRasterizerAndTheWhittedTracer) {
    // A Lambert floor and back wall under a point light with 1/(kc + kl d + kq d^2), a spot and a
    // directional light: at max depth 0 the path tracer's kd/pi BSDF with pi x colour radiance
    // gives the lecture's kd colour n.l, the same picture as both other renderers (box filter,
    // 64 samples per pixel in each; the path tracer's are jittered, the others' a grid).
    Scene s;
    s.camera.position = {0, 2, 5};
    s.camera.look_at = {0, 0.5f, 0};
    const std::uint32_t w = add_material(s, lambert(0.8f));
    Material tinted = lambert(0.5f);
    tinted.diffuse = {0.2f, 0.5f, 0.9f};
    const std::uint32_t t = add_material(s, tinted);
    add_object(s, make_plane(6, 4), w);
    add_object(s, make_plane(6, 4), t, translate({0, 1.5f, -2}) * rotate(kPi / 2, {1, 0, 0}));
    PointLight p;
    p.position = {-1, 1.5f, 1};
    p.attenuation = {1, 0.2f, 0.1f};
    p.color.diffuse = {1, 0.8f, 0.6f};
    SpotLight sp;
    sp.position = {1.5f, 3, 0.5f};
    sp.direction = normalize(Vec3{-0.3f, -1, -0.3f});
    sp.cutoff = radians(35);
    sp.exponent = 8;
    sp.color.diffuse = {0.8f, 0.8f, 1};
    SpotLight soft = sp; // glTF's smooth inner/outer fade, through the same shading core
    soft.position = {-1.5f, 3, 0};
    soft.direction = normalize(Vec3{0.2f, -1, -0.2f});
    soft.exponent = 0;
    soft.inner_cutoff = radians(15);
    DirectionalLight d;
    d.direction = normalize(Vec3{0.3f, -1, -0.6f});
    d.color.diffuse = {0.3f, 0.3f, 0.3f};
    s.lights = {p, sp, soft, d};
    RenderOptions o = opts(64, 48, 64);
    o.max_depth = 0;
    const Film path = render_path(s, o);
    o.renderer = Renderer::raster;
    const Film raster = render_raster(s, o);
    o.renderer = Renderer::trace;
    const Film whitted = render_trace(s, o);
    int close = 0, n = 0;
    double mean_diff = 0;
    for (std::size_t i = 0; i < path.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double a = path.pixels[i][c], b = raster.pixels[i][c], wt = whitted.pixels[i][c];
            mean_diff += std::abs(a - b);
            close += std::abs(a - b) <= 0.01 * std::max(b, 0.05) && std::abs(a - wt) <= 0.01 * std::max(wt, 0.05);
            ++n;
        }
    // All but the pixels the spot's cut-off edge crosses agree to 1%.
    EXPECT_GT(close, 0.97 * n);
    EXPECT_LT(mean_diff / n, 2e-3);
}

TEST(PathConvergence, ErrorFallsAsOneOverSqrtN) {
    // Against an independent high-sample reference (another seed): the RMSE falls at least as
    // fast as N^-1/2 (Owen-scrambled Sobol may do better). This proves the noise vanishes; that
    // the mean is right is what the closed-form tests (furnaces, closed sphere, area lights) prove.
    const Scene s = little_box();
    RenderOptions o = opts(24, 24, 16384);
    o.max_depth = 4;
    o.seed = 1;
    const Film ref = render_path(s, o);
    o.seed = 2;
    std::vector<double> e;
    for (int n : {16, 64, 256, 1024}) {
        o.spp = n;
        e.push_back(rmse(render_path(s, o), ref));
    }
    for (std::size_t i = 1; i < e.size(); ++i) EXPECT_LT(e[i], e[i - 1] * 0.6) << i; // 0.5 expected
    const double slope = std::log(e.back() / e.front()) / std::log(1024.0 / 16);
    EXPECT_LT(slope, -0.45);
}

TEST(PathDeterminism, SameFilmForAnyThreadCountAndAnySplitIntoPasses) {
    const Scene s = little_box();
    RenderOptions o = opts(20, 16, 8);
    o.threads = 1;
    PathTracer one(s, o);
    one.render_pass(8);
    const Film a = one.film();
    for (int threads : {2, 3}) {
        o.threads = threads;
        PathTracer pt(s, o);
        for (int k : {1, 3, 4}) pt.render_pass(k); // 8 samples in three passes
        const Film b = pt.film();
        ASSERT_EQ(pt.samples(), 8);
        ASSERT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Rgb)), 0) << threads;
        ASSERT_EQ(one.variance().values, pt.variance().values) << threads;
    }
}

TEST(PathDeterminism, BlocksAddedInOrderGiveTheFilmOfAnySplitIntoPasses) {
    // 2.5 blocks (B = 16 samples): passes that cross block boundaries anywhere, and blocks
    // rendered standalone (as other MPI ranks do) and added in order, give the same bits.
    constexpr int B = PathTracer::kBlockSamples;
    const int spp = 2 * B + B / 2;
    const Scene s = little_box();
    RenderOptions o = opts(20, 16, spp);
    o.threads = 2;
    PathTracer one(s, o);
    one.render_pass(spp);
    PathTracer split(s, o);
    for (int k : {5, B, 1, B - 3, 5}) split.render_pass(k); // 40 samples, across blocks
    ASSERT_EQ(split.samples(), spp);
    PathTracer worker(s, o), blocks(s, o);
    std::vector<BlockSums> parts;
    for (int k = 2; k >= 0; --k) parts.push_back(worker.render_block(k, k == 2 ? spp - 2 * B : B)); // any order
    EXPECT_EQ(worker.samples(), 0);
    EXPECT_THROW(blocks.add_block(parts[1]), std::invalid_argument); // block 1 before block 0
    for (int k = 0; k < 3; ++k) blocks.add_block(parts[2 - k]);
    EXPECT_THROW(blocks.add_block(parts[0]), std::invalid_argument); // nothing follows a partial block
    ASSERT_EQ(blocks.samples(), spp);
    EXPECT_EQ(blocks.rays(), one.rays());
    const auto same = [](const Film& a, const Film& b) {
        return std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Rgb)) == 0 && a.alpha == b.alpha;
    };
    EXPECT_TRUE(same(one.film(), split.film()));
    EXPECT_TRUE(same(one.film(), blocks.film()));
    EXPECT_EQ(one.variance().values, blocks.variance().values);
    // Passes may continue after blocks: block 2's open sums carry on as render_pass's do.
    PathTracer mixed(s, o);
    mixed.add_block(parts[2]);
    mixed.render_pass(spp - B);
    EXPECT_TRUE(same(one.film(), mixed.film()));
}

TEST(PathProgressive, CancelledPassLeavesTheFilmAsItWas) {
    // Cancelled from the progress callback in the middle of a pass (some tiles already added
    // their samples): the film, the sample count and the ray count are those before the pass.
    const Scene s = little_box();
    RenderOptions o = opts(64, 64, 4);
    o.threads = 1;
    PathTracer pt(s, o);
    pt.render_pass(2);
    const Film before = pt.film();
    const std::uint64_t rays = pt.rays();
    std::atomic<bool> cancel{false};
    float seen = 0;
    EXPECT_FALSE(pt.render_pass(
        2,
        [&](float f) {
            seen = f;
            if (f > 0.25f) cancel = true;
        },
        &cancel));
    EXPECT_GT(seen, 0.25f);
    EXPECT_LT(seen, 1.0f);
    EXPECT_EQ(pt.samples(), 2);
    EXPECT_EQ(pt.rays(), rays);
    const Film after = pt.film();
    EXPECT_EQ(std::memcmp(before.pixels.data(), after.pixels.data(), before.pixels.size() * sizeof(Rgb)), 0);
}

TEST(PathVariance, VarianceOfTheMeanShrinksAsOneOverN) {
    const Scene s = little_box();
    RenderOptions o = opts(16, 16, 64);
    PathTracer pt(s, o);
    pt.render_pass(64);
    const auto luminance_sum = [](const ValueImage& var) { // over every pixel
        double sum = 0;
        for (std::size_t i = 0; i < var.pixel_count(); ++i) sum += luminance(var.rgb(i));
        return sum;
    };
    const double v64 = luminance_sum(pt.variance());
    pt.render_pass(192);
    const double v256 = luminance_sum(pt.variance());
    EXPECT_NEAR(v256 / v64, 0.25, 0.08);
}

TEST(PathEmission, LeavesTheFrontSideOnlyUnlessTwoSided) {
    // An emissive square facing +y seen from above shows its emission; from below it is black,
    // in the path tracer and the Whitted tracer; two-sided emission shows from both sides.
    for (bool two_sided : {false, true})
        for (float eye_y : {3.0f, -3.0f}) {
            Scene s;
            s.camera.position = {0, eye_y, 0.01f};
            s.camera.look_at = {0, 0, 0};
            Material m = black();
            m.emission = {2, 2, 2};
            m.two_sided_emission = two_sided;
            add_object(s, make_plane(4), add_material(s, m));
            const float expected = two_sided || eye_y > 0 ? 2.0f : 0.0f;
            RenderOptions o = opts(8, 8, 4);
            EXPECT_NEAR(render_path(s, o).at(4, 4).x, expected, 1e-5) << two_sided << " " << eye_y;
            o.renderer = Renderer::trace;
            o.spp = 1;
            EXPECT_NEAR(render_trace(s, o).at(4, 4).x, expected, 1e-5) << two_sided << " " << eye_y;
        }
}

TEST(PathAreaLight, SmallSphereLightObeysTheInverseSquareLaw) {
    // A small emissive sphere (radius r, radiance Le) above a Lambert floor: the irradiance below
    // it at distance h is pi Le r^2 / h^2 (exactly: pi Le sin^2 of the subtended half-angle), so
    // the floor's radiance is kd Le (r / h)^2, the point-light closed form.
    Scene s;
    s.camera.type = Camera::Type::orthographic;
    s.camera.position = {3, 0.3f, 0}; // from the side, under the light: the view sees the floor only
    s.camera.look_at = {0, 0, 0};
    s.camera.height = 0.01f;
    const float r = 0.1f, h = 2, kd = 0.5f, le = 50;
    add_object(s, make_plane(10), add_material(s, lambert(kd)));
    Material light = black();
    light.emission = {le, le, le};
    add_object(s, make_sphere(r, 16), add_material(s, light), translate({0, h, 0}), r);
    RenderOptions o = opts(4, 4, 256);
    o.max_depth = 0;
    const Stats st = over_covered(render_path(s, o), 0);
    EXPECT_NEAR(st.mean, kd * le * (r * r) / (h * h), 0.01 * kd * le * (r * r) / (h * h));
}

TEST(PathAreaLight, SquareLightFarFromTheOriginObeysTheFormFactor) {
    // A square emitter of side a facing down at height h over a Lambert floor, both 20 units
    // above the origin (where ray offsets are largest): the floor below its centre has radiance
    // kd Le F, F the form factor of a differential area to a parallel square (four corner
    // rectangles of a/2 x a/2: F = 4/(2 pi) [A/sqrt(1+A^2) atan(A/sqrt(1+A^2)) x 2], A = a/(2h)).
    // A one-sided emitter turned away gives nothing by either estimator.
    const float a = 1, h = 0.5f, kd = 0.5f, le = 2, y0 = 20;
    const double A = a / (2.0 * h), q = A / std::sqrt(1 + A * A);
    const double form = 4 / (2 * kPi) * (2 * q * std::atan(q));
    for (bool facing : {true, false})
        for (PathSampling ps : {PathSampling::mis, PathSampling::light, PathSampling::bsdf}) {
            Scene s;
            s.camera.type = Camera::Type::orthographic;
            s.camera.position = {3, y0 + 2.5f, 0}; // steep enough for a small footprint, under the light
            s.camera.look_at = {0, y0, 0};
            s.camera.height = 0.01f;
            add_object(s, make_plane(10), add_material(s, lambert(kd)), translate({0, y0, 0}));
            Material light = black();
            light.emission = {le, le, le};
            add_object(s, make_plane(a), add_material(s, light),
                       translate({0, y0 + h, 0}) * rotate(facing ? kPi : 0, {1, 0, 0}));
            RenderOptions o = opts(4, 4, 1024);
            o.max_depth = 0;
            o.path_sampling = ps;
            const Stats st = over_covered(render_path(s, o), 0);
            const double expected = facing ? kd * le * form : 0;
            EXPECT_NEAR(st.mean, expected, 0.01 * kd * le * form) << facing << " " << kPathSamplingNames[int(ps)];
        }
}

TEST(ThinLens, EveryLensRayOfAPixelMeetsAtTheFocusDistance) {
    Camera c;
    c.position = {1, 2, 6};
    c.look_at = {0, 0.5f, 0};
    c.aperture = 0.5f;
    c.focus_distance = 4;
    const CameraMatrices m = camera_matrices(c, 4.0f / 3.0f, {});
    const Ray pin = camera_ray(c, m, 13.5f, 40.25f, 64, 48);
    const Vec3 focal = pin.origin + pin.direction * (c.focus_distance / dot(pin.direction, m.forward));
    for (Vec2 u : {Vec2{0.1f, 0.2f}, Vec2{0.9f, 0.4f}, Vec2{0.5f, 0.99f}}) {
        const Ray r = camera_ray(c, m, 13.5f, 40.25f, 64, 48, u);
        EXPECT_LE(length(r.origin - c.position), c.aperture / 2 + 1e-5f); // on the lens
        EXPECT_NEAR(dot(r.origin - c.position, m.forward), 0, 1e-5f);     // in the lens plane
        const float t = dot(focal - r.origin, r.direction);
        EXPECT_LT(length(r.origin + r.direction * t - focal), 1e-4f);
    }
}

TEST(SceneWarnings, NothingLightsOrEmissionUnusedAreSaidOnce) {
    Scene s;
    add_object(s, make_sphere(1, 8), add_material(s, lambert(0.5f)));
    RenderOptions raster, path;
    path.renderer = Renderer::path;
    const auto says = [](const std::vector<std::string>& w, const char* what) {
        return w.size() == 1 && w[0].find(what) != std::string::npos;
    };
    EXPECT_TRUE(says(scene_warnings(s, raster), "nothing lights the scene"));
    EXPECT_TRUE(says(scene_warnings(s, path), "nothing lights the scene"));
    // Ambient light lights the lecture's renderers, not the path tracer.
    s.ambient = {0.1f, 0.1f, 0.1f};
    EXPECT_TRUE(scene_warnings(s, raster).empty());
    EXPECT_TRUE(says(scene_warnings(s, path), "nothing lights the scene"));
    s.ambient = {0, 0, 0};
    // A reflection-only environment lights nothing in the rasterizer; the path tracer uses it.
    s.environment.color = {1, 1, 1};
    s.environment.illuminate = false;
    EXPECT_TRUE(says(scene_warnings(s, raster), "nothing lights the scene"));
    EXPECT_TRUE(scene_warnings(s, path).empty());
    s.environment.illuminate = true;
    EXPECT_TRUE(scene_warnings(s, raster).empty());
    // Emission: a light in the path tracer, only a glow elsewhere.
    s.environment = {};
    Material glow = black();
    glow.name = "lamp";
    glow.emission = {1, 1, 1};
    add_object(s, make_sphere(0.2f, 8), add_material(s, glow), translate({0, 2, 0}));
    EXPECT_TRUE(says(scene_warnings(s, raster), "emissive material 'lamp' glows but lights nothing else"));
    EXPECT_TRUE(scene_warnings(s, path).empty());
    RenderOptions trace;
    trace.renderer = Renderer::trace;
    s.lights.push_back(PointLight{});
    EXPECT_TRUE(says(scene_warnings(s, trace), "in the Whitted tracer; --renderer path"));
}
