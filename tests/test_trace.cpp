// The ray tracer against closed forms and invariants: furnace tests (glass and conductor spheres
// in a uniform environment), recursion depth, agreement with the rasterizer on unshadowed direct
// light, hard-shadow boundaries, no self-intersection acne, soft-shadow convergence, refraction
// geometry through a slab, and thread-count independence.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstring>
#include <utility>

#include "scene/camera_lanes.h"
#include "shade/raster.h"
#include "shade/texture.h"
#include "shade/trace.h"
#include "test_util.h"
#include "trace/whitted.h"

using namespace shade;
using namespace shade::test;

namespace {
RenderOptions opts(int w, int h) {
    RenderOptions o;
    o.width = w;
    o.height = h;
    o.renderer = Renderer::trace;
    return o;
}
Scene ortho_front(float view_height) {
    Scene s;
    s.camera.type = Camera::Type::orthographic;
    s.camera.position = {0, 0, 10};
    s.camera.look_at = {0, 0, 0};
    s.camera.height = view_height;
    return s;
}
} // namespace

TEST(TraceFurnace, GlassSphereInAWhiteEnvironmentStaysWhite) {
    // A non-absorbing dielectric splits every ray into F and 1 - F: energy is conserved, so a
    // uniform white environment seen through (and in) the sphere stays white.
    Scene s;
    s.camera.position = {0, 0, 4};
    s.environment.color = {1, 1, 1};
    Material glass = black();
    glass.reflection = glass.transmission = {1, 1, 1};
    glass.fresnel = FresnelMode::dielectric;
    glass.ior = 1.5f;
    add_object(s, make_sphere(1, 8), add_material(s, glass), {}, 1.0f);
    RenderOptions o = opts(48, 48);
    o.max_depth = 16;
    const Film f = render_trace(s, o);
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x)
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(f.at(x, y)[c], 1.0f, 0.01f) << x << "," << y;
}

TEST(TraceFurnace, ConductorSphereShowsItsFresnelCurve) {
    // Orthographic view of a gold sphere in a uniform environment of radiance 1, one bounce: the
    // pixel at distance r from the centre reflects with cos(theta) = sqrt(1 - (r/R)^2).
    const int size = 64;
    const float R = 1;
    Scene s = ortho_front(2.2f);
    s.environment.color = {1, 1, 1};
    Material gold = black();
    const MeasuredMetal* au = find_metal("gold");
    gold.fresnel = FresnelMode::conductor;
    gold.eta = au->eta;
    gold.k = au->k;
    gold.reflection = {1, 1, 1};
    add_object(s, make_sphere(R, 8), add_material(s, gold), {}, R);
    RenderOptions o = opts(size, size);
    o.max_depth = 1;
    const Film f = render_trace(s, o);
    int checked = 0;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float px = ((x + 0.5f) / size - 0.5f) * 2.2f, py = (0.5f - (y + 0.5f) / size) * 2.2f;
            const float r = std::hypot(px, py) / R;
            if (r > 0.99f) {
                if (r > 1.01f) EXPECT_EQ(f.at(x, y), (Rgb{1, 1, 1}));
                continue;
            }
            const float cos_t = std::sqrt(1 - r * r);
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(f.at(x, y)[c], fresnel_conductor(cos_t, au->eta[c], au->k[c]), 2e-4f) << x << "," << y;
            ++checked;
        }
    EXPECT_GT(checked, 2000);
}

TEST(TraceDepth, MaxDepthCountsBounces) {
    // A perfect mirror (no local terms) in a white environment: depth 0 shows only local shading
    // (black), depth 1 shows what the mirror ray sees.
    Scene s = ortho_front(4);
    s.environment.color = {0.5f, 0.5f, 0.5f};
    Material mirror = black();
    mirror.reflection = {1, 1, 1};
    add_object(s, make_sphere(1, 8), add_material(s, mirror), {}, 1.0f);
    RenderOptions o = opts(16, 16);
    o.max_depth = 0;
    EXPECT_EQ(render_trace(s, o).at(8, 8), (Rgb{0, 0, 0}));
    o.max_depth = 1;
    EXPECT_NEAR(render_trace(s, o).at(8, 8).x, 0.5f, 1e-6f);
}

TEST(TraceVsRaster, AgreeOnUnshadowedDirectLight) {
    // The same triangle mesh (a tessellated sphere, convex: nothing shadows it), two lights, the
    // same camera and pixel centres: the two renderers agree away from the silhouette.
    Scene s;
    s.camera.position = {0.5f, 1, 4};
    s.ambient = {0.05f, 0.05f, 0.05f};
    s.lights.push_back(DirectionalLight{normalize(Vec3{-1, -1, -1}), {}});
    PointLight p;
    p.position = {2, 2, 2};
    p.attenuation = {1, 0, 0.1f};
    s.lights.push_back(p);
    Material m;
    m.diffuse = {0.6f, 0.4f, 0.3f};
    m.specular = {0.5f, 0.5f, 0.5f};
    m.shininess = 20;
    add_object(s, make_sphere(1, 48), add_material(s, m)); // a mesh in both renderers
    RenderOptions o = opts(64, 64);
    const Film t = render_trace(s, o);
    o.renderer = Renderer::raster;
    const Film r = render_raster(s, o);
    int compared = 0;
    for (int y = 1; y < 63; ++y)
        for (int x = 1; x < 63; ++x) {
            bool interior = true; // all 8 neighbours covered in the raster image
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) interior &= r.at(x + dx, y + dy).x > 0;
            if (!interior) continue;
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(t.at(x, y)[c], r.at(x, y)[c], 2e-3f) << x << "," << y;
            ++compared;
        }
    EXPECT_GT(compared, 800);
}

TEST(TraceShadows, HardShadowWhereGeometrySaysItIs) {
    // A square occluder [-1,1]^2 at height 1 above the floor, light travelling along (0.5,-1,0):
    // the shadow is the square shifted by +0.5 in x. Seen from straight above, the part x in
    // (1, 1.5] is visible beside the occluder.
    const int size = 80;
    Scene s;
    s.camera.type = Camera::Type::orthographic;
    s.camera.position = {0, 10, 0};
    s.camera.up = {0, 0, -1};
    s.camera.height = 4;
    s.lights.push_back(DirectionalLight{normalize(Vec3{0.5f, -1, 0}), {}});
    const std::uint32_t white = add_material(s, lambert(1));
    add_object(s, make_plane(10), white);
    add_object(s, make_plane(2), white, translate({0, 1, 0}));
    const Film f = render_trace(s, opts(size, size));
    const float lit = 1 / length(Vec3{0.5f, -1, 0});
    int shadowed = 0, bright = 0;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float wx = ((x + 0.5f) / size - 0.5f) * 4, wz = ((y + 0.5f) / size - 0.5f) * 4;
            if (std::abs(wx) < 1.02f && std::abs(wz) < 1.02f) continue; // the occluder (and its edge)
            const bool in_shadow = wx > 1.02f && wx < 1.48f && std::abs(wz) < 0.98f;
            const bool outside = wx > 1.52f || std::abs(wz) > 1.02f || wx < -1.02f;
            if (in_shadow) {
                ASSERT_EQ(f.at(x, y).x, 0.0f) << wx << "," << wz;
                ++shadowed;
            } else if (outside) {
                ASSERT_NEAR(f.at(x, y).x, lit, 1e-5f) << wx << "," << wz;
                ++bright;
            }
        }
    EXPECT_GT(shadowed, 100);
    EXPECT_GT(bright, 3000);
}

TEST(TraceShadows, NoAcneOnCurvedSmoothMeshesOrFlatSurfaces) {
    // A coarse smooth-shaded mesh sphere and a floor under a low light: the tracer (with shadow
    // rays) matches the rasterizer (without) wherever n.l > 0.3, where nothing is in the way.
    Scene s;
    s.camera.position = {0, 0.5f, 5};
    s.lights.push_back(DirectionalLight{normalize(Vec3{-1, -0.6f, -0.3f}), {}});
    add_object(s, make_sphere(1, 12), add_material(s, lambert(0.8f)));
    const Film t = render_trace(s, opts(96, 96));
    RenderOptions o = opts(96, 96);
    o.renderer = Renderer::raster;
    const Film r = render_raster(s, o);
    int checked = 0;
    for (std::size_t i = 0; i < t.pixels.size(); ++i) {
        if (r.pixels[i].x < 0.8f * 0.3f) continue; // includes the background and the terminator region
        ASSERT_NEAR(t.pixels[i].x, r.pixels[i].x, 1e-3f) << "pixel " << i;
        ++checked;
    }
    EXPECT_GT(checked, 500);
    // A large floor under a grazing light (n.l = 0.05), far from the origin: no speckles.
    Scene f;
    f.camera.position = {1000, 3, 1000};
    f.camera.look_at = {1000, 0, 990};
    f.lights.push_back(DirectionalLight{normalize(Vec3{0.3f, -0.05f, 0.95f}), {}});
    add_object(f, make_plane(200), add_material(f, lambert(1)), translate({1000, 0, 1000}));
    const Film ft = render_trace(f, opts(64, 48));
    RenderOptions fo = opts(64, 48);
    fo.renderer = Renderer::raster;
    const Film fr = render_raster(f, fo);
    for (std::size_t i = 0; i < ft.pixels.size(); ++i)
        if (fr.pixels[i].x > 0) ASSERT_NEAR(ft.pixels[i].x, fr.pixels[i].x, 1e-4f) << "floor pixel " << i;
}

TEST(TraceShadows, SoftShadowsConvergeWithMoreSamples) {
    Scene s;
    s.camera.type = Camera::Type::orthographic;
    s.camera.position = {0, 10, 0};
    s.camera.up = {0, 0, -1};
    s.camera.height = 4;
    PointLight l;
    l.position = {0, 3, 0};
    l.radius = 0.6f;
    l.attenuation = {1, 0, 0};
    s.lights.push_back(l);
    const std::uint32_t white = add_material(s, lambert(1));
    add_object(s, make_plane(10), white);
    add_object(s, make_sphere(0.5f, 8), white, translate({0.8f, 1.5f, 0}), 0.5f);
    RenderOptions o = opts(48, 48);
    o.light_samples = 1024;
    const Film ref = render_trace(s, o);
    auto rmse = [&](int n) {
        o.light_samples = n;
        const Film f = render_trace(s, o);
        double e = 0;
        for (std::size_t i = 0; i < f.pixels.size(); ++i) e += std::pow(f.pixels[i].x - ref.pixels[i].x, 2.0f);
        return std::sqrt(e / static_cast<double>(f.pixels.size()));
    };
    const double e4 = rmse(4), e16 = rmse(16), e64 = rmse(64);
    EXPECT_GT(e4, 1e-4);
    EXPECT_LT(e16, e4);
    EXPECT_LT(e64, e16);
    EXPECT_LT(e64, 0.25 * e4);
    // The penumbra exists: some floor pixels are between fully lit and fully dark.
    int partial = 0;
    for (const Rgb& c : ref.pixels) partial += c.x > 0.05f && c.x < 0.9f * ref.at(0, 0).x;
    EXPECT_GT(partial, 20);
}

TEST(TraceGeometry, RefractionThroughASlabIsParallelAndDisplaced) {
    // A ray through a glass slab of thickness d leaves parallel to its entry, displaced sideways by
    // d sin(theta_i - theta_t) / cos(theta_t): intersect, refract, offset, intersect, refract.
    Scene s;
    s.materials.push_back(Material{});
    s.meshes.push_back(make_box({10, 1, 10}));
    s.objects.push_back({"slab", 0, 0, {}, 0});
    const TraceScene accel(s);
    const float theta = radians(35), eta = 1.5f;
    const Vec3 d = normalize(Vec3{std::sin(theta), -std::cos(theta), 0});
    const Ray in{{-2, 3, 0.3f}, d};
    const auto h1 = accel.intersect(in);
    ASSERT_TRUE(h1);
    EXPECT_NEAR(h1->p.y, 0.5f, 1e-6f);
    const auto t1 = refract(-d, h1->n, eta);
    ASSERT_TRUE(t1);
    const auto h2 = accel.intersect({offset_ray_origin(h1->p, h1->p_error, h1->ng, *t1), *t1});
    ASSERT_TRUE(h2);
    EXPECT_NEAR(h2->p.y, -0.5f, 1e-6f);
    const auto t2 = refract(-*t1, -h2->n, 1 / eta);
    ASSERT_TRUE(t2);
    EXPECT_NEAR(t2->x, d.x, 1e-6f);
    EXPECT_NEAR(t2->y, d.y, 1e-6f);
    const float theta_t = std::asin(std::sin(theta) / eta);
    const float expected_shift = 1.0f * std::sin(theta - theta_t) / std::cos(theta_t);
    // Distance between the exit ray and the unrefracted line, measured perpendicular to d.
    const Vec3 delta = h2->p - in.origin;
    EXPECT_NEAR(length(delta - d * dot(delta, d)), expected_shift, 1e-5f);
}

TEST(TraceGeometry, MirrorReflectionHitsTheHandComputedPoint) {
    // A ray down onto a mirror floor at 45 degrees reflects to a wall at x = 5: it must hit the
    // wall at the height the mirror law gives.
    Scene s;
    s.materials.push_back(Material{});
    s.meshes.push_back(make_plane(20));
    s.meshes.push_back(make_box({0.1f, 20, 20}));
    s.objects.push_back({"floor", 0, 0, {}, 0});
    s.objects.push_back({"wall", 1, 0, translate({5.05f, 0, 0}), 0});
    const TraceScene accel(s);
    const Vec3 d = normalize(Vec3{1, -1, 0});
    const auto h = accel.intersect({{-2, 2, 0}, d});
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->p.x, 0, 1e-6f);
    const Vec3 r = reflect(-d, h->n);
    const auto w = accel.intersect({offset_ray_origin(h->p, h->p_error, h->ng, r), r});
    ASSERT_TRUE(w);
    EXPECT_NEAR(w->p.x, 5.0f, 1e-5f);
    EXPECT_NEAR(w->p.y, 5.0f, 5e-5f); // the origin offset (256 ulps) shifts it by ~1e-5
}

TEST(TraceGeometry, ExactSphereIntersection) {
    Scene s;
    s.materials.push_back(Material{});
    s.meshes.push_back(make_sphere(2, 6)); // coarse mesh: the tracer must not use it
    s.objects.push_back({"ball", 0, 0, translate({1, 0, 0}) * scale({1, 1, 1}), 2.0f});
    const TraceScene accel(s);
    const auto h = accel.intersect({{1, 0, 10}, {0, 0, -1}});
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->t, 8.0f, 1e-5f);
    EXPECT_NEAR(h->ng.z, 1.0f, 1e-6f);
    const float a = radians(30); // off-centre: exact sphere, not the 6-segment mesh
    const auto g = accel.intersect({{1 + 2 * std::sin(a), 0, 10}, {0, 0, -1}});
    ASSERT_TRUE(g);
    EXPECT_NEAR(g->p.z, 2 * std::cos(a), 1e-5f);
    EXPECT_FALSE(accel.intersect({{3.01f, 0, 10}, {0, 0, -1}}));
    // From inside, the far wall.
    const auto in = accel.intersect({{1, 0, 0}, {0, 1, 0}});
    ASSERT_TRUE(in);
    EXPECT_NEAR(in->t, 2.0f, 1e-5f);
}

TEST(TraceDeterminism, IdenticalForAnyThreadCount) {
    Scene s;
    s.camera.position = {3, 2, 5};
    s.camera.look_at = {0, 0.5f, 0};
    s.environment.color = {0.2f, 0.3f, 0.4f};
    PointLight l;
    l.position = {2, 4, 2};
    l.radius = 0.5f;
    s.lights.push_back(l);
    Material glass = black();
    glass.reflection = glass.transmission = {1, 1, 1};
    glass.fresnel = FresnelMode::dielectric;
    const std::uint32_t g = add_material(s, glass);
    add_object(s, make_sphere(0.7f, 8), g, translate({0, 0.7f, 0}), 0.7f);
    add_object(s, make_teapot(3), add_material(s, lambert(0.7f)),
               translate({-1.5f, 0, -1}) * scale({0.4f, 0.4f, 0.4f}));
    add_object(s, make_plane(10), add_material(s, lambert(0.5f)));
    RenderOptions o = opts(70, 50);
    o.spp = 3;
    o.light_samples = 4;
    o.threads = 1;
    const Film ref = render_trace(s, o);
    for (int t : {2, 5}) {
        o.threads = t;
        const Film f = render_trace(s, o);
        EXPECT_EQ(std::memcmp(ref.pixels.data(), f.pixels.data(), f.pixels.size() * sizeof(Rgb)), 0) << t;
    }
    o.seed = 7; // a different seed changes the noise
    const Film other = render_trace(s, o);
    EXPECT_NE(std::memcmp(ref.pixels.data(), other.pixels.data(), other.pixels.size() * sizeof(Rgb)), 0);
}

TEST(TraceSampling, OneSampleGoesThroughThePixelCentre) {
    // With spp 1 the tracer and the rasterizer see the same point: an emissive square whose edge
    // lies at x = 10.5 pixels covers pixel 10's centre in neither (top-left rule: a right edge).
    Scene s = ortho_front(16);
    Material e = black();
    e.emission = {1, 1, 1};
    add_object(s, make_box({4, 4, 0.1f}), add_material(s, e), translate({0.5f, 0, 0}));
    const Film f = render_trace(s, opts(16, 16));
    EXPECT_EQ(f.at(9, 8).x, 1.0f);
    EXPECT_EQ(f.at(11, 8).x, 0.0f);
}

TEST(TraceEnvironment, EscapingRaysSeeTheEnvironmentAndRasterMatches) {
    Scene s;
    s.camera.position = {0, 0, 1};
    auto img = std::make_shared<EnvironmentImage>();
    img->width = 8;
    img->height = 4;
    for (int i = 0; i < 32; ++i) img->texels.push_back({static_cast<float>(i % 8), static_cast<float>(i / 8), 1});
    s.environment.image = img;
    s.materials.push_back(Material{});
    s.meshes.push_back(make_box({0.01f, 0.01f, 0.01f}));
    s.objects.push_back({"dot", 0, 0, translate({0, 0, -50}), 0});
    RenderOptions o = opts(20, 10);
    const Film t = render_trace(s, o);
    o.renderer = Renderer::raster;
    const Film r = render_raster(s, o);
    // Looking down -z: u = 0.5, v = 0.5 (the horizon at the middle of the image).
    EXPECT_NEAR(
        t.at(0, 5).y,
        environment_radiance(
            s.environment, camera_ray(s.camera, camera_matrices(s.camera, 2, s.bounds()), 0.5f, 5.5f, 20, 10).direction)
            .y,
        1e-5f);
    for (std::size_t i = 0; i < t.pixels.size(); ++i)
        if (i != 10 * 5 + 10 && i != 10 * 4 + 10) EXPECT_NEAR(t.pixels[i].x, r.pixels[i].x, 1e-4f) << i;
}

TEST(TraceEnvironment, EquirectangularLookupConvention) {
    Environment e;
    auto img = std::make_shared<EnvironmentImage>();
    img->width = 4;
    img->height = 2;
    // Columns: u in [0, .25) red, [.25,.5) green, [.5,.75) blue, [.75, 1) white; both rows equal.
    const Rgb cols[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) img->texels.push_back(cols[x]);
    e.image = img;
    // -z is u = 0.5 (the seam between green and blue: their mean); +x is u = 0.75.
    const Rgb fwd = environment_radiance(e, {0, 0, -1});
    EXPECT_NEAR(fwd.y, 0.5f, 1e-5f);
    EXPECT_NEAR(fwd.z, 0.5f, 1e-5f);
    const Rgb right = environment_radiance(e, {1, 0, 0}); // the seam between blue and white
    EXPECT_NEAR(right.x, 0.5f, 1e-5f);
    EXPECT_NEAR(right.y, 0.5f, 1e-5f);
    EXPECT_NEAR(right.z, 1.0f, 1e-5f);
    // Rotated by 90 degrees (counter-clockwise from above), +x sees what +z saw: u = 1, the seam
    // between white and red.
    e.rotation = radians(90);
    const Rgb rotated = environment_radiance(e, {1, 0, 0});
    EXPECT_NEAR(rotated.x, 1.0f, 1e-5f);
    EXPECT_NEAR(rotated.y, 0.5f, 1e-5f);
    EXPECT_NEAR(rotated.z, 0.5f, 1e-5f);
    Environment uniform;
    uniform.color = {0.25f, 0.5f, 1};
    uniform.intensity = 2;
    EXPECT_EQ(environment_radiance(uniform, {0, 1, 0}), (Rgb{0.5f, 1, 2}));
    EXPECT_EQ(environment_mean(uniform), (Rgb{0.5f, 1, 2}));
}

TEST(TraceGeometry, ManyExactSpheres) {
    // Embree keeps a pointer to each sphere: adding more must not move the earlier ones.
    Scene s;
    s.materials.push_back(Material{});
    s.meshes.push_back(make_sphere(1, 6));
    for (int i = 0; i < 9; ++i) s.objects.push_back({"ball", 0, 0, translate({3.0f * i, 0, 0}), 1.0f});
    const TraceScene accel(s);
    for (int i = 0; i < 9; ++i) {
        const auto h = accel.intersect({{3.0f * i, 0, 10}, {0, 0, -1}});
        ASSERT_TRUE(h) << i;
        EXPECT_NEAR(h->t, 9.0f, 1e-5f) << i;
        EXPECT_EQ(h->object, static_cast<std::uint32_t>(i));
    }
}

namespace {
// Uniform floats in [0, 1) from a 64-bit linear congruential generator (the same stream on every
// platform, unlike the standard distributions).
struct Uniform {
    std::uint64_t state;
    float operator()() {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return static_cast<float>(state >> 40) * 0x1p-24f;
    }
};

// A small scene with everything the packet path must handle as the single-ray path does: a
// mesh, exact mirror and glass spheres (user geometry), an alpha-masked quad (filter
// callbacks), a checker floor, hard and spherical lights and a sampled environment.
Scene packet_scene() {
    Scene s;
    s.camera.position = {0, 2, 6};
    s.camera.look_at = {0, 0.6f, 0};
    s.environment.color = {0.2f, 0.25f, 0.3f};
    s.environment.illuminate = true;
    s.ambient = {0.05f, 0.05f, 0.05f};
    DirectionalLight d;
    d.direction = {-0.4f, -1, -0.6f};
    s.lights.push_back(d);
    PointLight hard;
    hard.position = {-2, 3, 2};
    s.lights.push_back(hard);
    PointLight soft;
    soft.position = {2, 3, 1};
    soft.radius = 0.4f;
    s.lights.push_back(soft);
    Material mirror = black();
    mirror.reflection = {0.9f, 0.9f, 0.9f};
    Material glass = black();
    glass.reflection = glass.transmission = {1, 1, 1};
    glass.fresnel = FresnelMode::dielectric;
    glass.absorption = {0.2f, 0.1f, 0.05f};
    Material shiny = lambert(0.6f);
    shiny.specular = {0.5f, 0.5f, 0.5f};
    shiny.shininess = 40;
    add_object(s, make_sphere(0.6f, 8), add_material(s, mirror), translate({-1.3f, 0.6f, 0}), 0.6f);
    add_object(s, make_sphere(0.6f, 8), add_material(s, glass), translate({1.3f, 0.6f, 0.3f}), 0.6f);
    add_object(s, make_teapot(3), add_material(s, shiny), translate({0, 0, -1}) * scale({0.5f, 0.5f, 0.5f}));
    // An alpha-masked quad: a 2x2 texture whose left column is transparent.
    Material masked = lambert(0.8f);
    masked.color_map.texture = make_texture(2, 2, {{1, 1, 1, 0}, {1, 1, 1, 1}, {1, 1, 1, 0}, {1, 1, 1, 1}});
    masked.alpha_mask = true;
    Mesh quad = make_plane(1.2f);
    quad.uvs = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
    add_object(s, quad, add_material(s, masked), translate({0, 1.4f, 0.8f}) * rotate(radians(70), {1, 0, 0}));
    add_object(s, make_plane(8, 8, 0), add_material(s, lambert(0.7f)));
    add_object(s, make_plane(8, 8, 1), add_material(s, lambert(0.2f)));
    return s;
}

// The single-ray and packet pictures of one scene, after checking that they cast the same rays
// and that no pixel differs by more than 1e-4 (nor its coverage, when `alpha`).
std::pair<Film, Film> single_and_packet_pictures(const TraceScene& accel, const Scene& s, const RenderOptions& o,
                                                 bool alpha) {
    TraceStats single_stats, packet_stats;
    Film single = detail::render_whitted(accel, s, o, {}, &single_stats, false);
    Film packets = detail::render_whitted(accel, s, o, {}, &packet_stats, true);
    EXPECT_EQ(single_stats.rays, packet_stats.rays);
    int differ = 0;
    float worst = 0;
    for (std::size_t i = 0; i < single.pixels.size(); ++i) {
        const float d = max_component(detail::abs(single.pixels[i] - packets.pixels[i]));
        worst = std::max(worst, d);
        differ += d > 1e-4f;
        if (alpha) EXPECT_EQ(single.alpha[i], packets.alpha[i]) << i;
    }
    EXPECT_EQ(differ, 0) << "worst " << worst;
    return {std::move(single), std::move(packets)};
}
} // namespace

TEST(TracePackets, BatchedLightsAsTheScalarLightLoop) {
    // With point-like lights only and fast math, packets light their hits with the SIMD kernels
    // (material by material, the other materials lane by lane); single rays take the scalar light
    // loop. Both give the same picture up to float rounding, for every classic model, ambient light
    // parts, a spot light with a fade, both lighting equations, and the materials the kernels do
    // not take (pbr, a Fresnel-weighted highlight, a texture) mixed into the same packets.
    Scene s = packet_scene();
    std::get<PointLight>(s.lights[2]).radius = 0; // no spherical light: the batched path
    SpotLight spot;
    spot.position = {0, 3, 2};
    spot.direction = normalize(Vec3{0, -1, -0.5f});
    spot.cutoff = radians(35);
    spot.inner_cutoff = radians(20);
    spot.exponent = 8;
    spot.attenuation = {1, 0.1f, 0.02f};
    spot.color.ambient = {0.1f, 0.05f, 0.02f};
    s.lights.push_back(spot);
    Material& shiny = s.materials[s.objects[2].material];
    shiny.model = ReflectionModel::blinn_phong;
    shiny.ambient = {0.3f, 0.2f, 0.1f};
    Material phong = lambert(0.5f);
    phong.model = ReflectionModel::phong;
    phong.specular = {0.4f, 0.4f, 0.4f};
    phong.shininess = 30;
    phong.normalized = true;
    Material pbr;
    pbr.model = ReflectionModel::pbr;
    pbr.base_color = {0.8f, 0.3f, 0.2f};
    pbr.roughness = 0.4f;
    Material fresnel_highlight = phong;
    fresnel_highlight.model = ReflectionModel::blinn_phong;
    fresnel_highlight.fresnel_specular = true;
    fresnel_highlight.fresnel = FresnelMode::schlick;
    add_object(s, make_sphere(0.3f, 8), add_material(s, phong), translate({-0.4f, 0.3f, 1.2f}), 0.3f);
    add_object(s, make_sphere(0.3f, 8), add_material(s, pbr), translate({0.3f, 0.3f, 1.3f}), 0.3f);
    add_object(s, make_sphere(0.25f, 8), add_material(s, fresnel_highlight), translate({0.9f, 0.25f, 1.4f}), 0.25f);
    const TraceScene accel(s);
    for (const LightingEquation eq : {LightingEquation::lecture, LightingEquation::opengl}) {
        RenderOptions o = opts(61, 43);
        o.lighting = eq;
        o.math = MathMode::fast;
        o.max_depth = 3;
        const Film single = single_and_packet_pictures(accel, s, o, false).first;
        float lo = INFINITY, hi = 0;
        for (const Rgb& p : single.pixels) lo = std::min(lo, luminance(p)), hi = std::max(hi, luminance(p));
        EXPECT_GT(hi - lo, 0.3f);
    }
}

TEST(TracePackets, SameHitsAsOneRayAtATime) {
    // Random rays through the scene, in random subsets of lanes: intersect_packet and occluded_packet answer
    // what intersect and occluded answer ray by ray.
    const Scene s = packet_scene();
    const TraceScene accel(s);
    Uniform uniform{12345};
    int hits = 0, blocked_count = 0;
    for (int batch = 0; batch < 400; ++batch) {
        Ray rays[TraceScene::kPacket];
        float t_max[TraceScene::kPacket];
        // Coherent batches (one origin, nearby directions) and incoherent ones.
        const Vec3 eye{uniform() * 6 - 3, uniform() * 3, uniform() * 6 - 3};
        const bool coherent = batch % 2 == 0;
        const Vec3 centre = normalize(Vec3{uniform() - 0.5f, uniform() - 0.7f, uniform() - 0.5f});
        for (int k = 0; k < TraceScene::kPacket; ++k) {
            const Vec3 jitter{uniform() - 0.5f, uniform() - 0.5f, uniform() - 0.5f};
            const Vec3 o = coherent ? eye : Vec3{uniform() * 6 - 3, uniform() * 3, uniform() * 6 - 3};
            rays[k] = {o, normalize(coherent ? centre + jitter * 0.1f : jitter)};
            t_max[k] = 0.5f + 6 * uniform();
        }
        const unsigned all = (1u << TraceScene::kPacket) - 1;
        const unsigned active = batch < 50 ? all : static_cast<unsigned>(uniform() * static_cast<float>(all + 1));
        std::optional<SurfaceHit> h[TraceScene::kPacket];
        bool blocked[TraceScene::kPacket];
        accel.intersect_packet(rays, active, h);
        accel.occluded_packet(rays, t_max, active, blocked);
        // The same shadow queries in lanes; inactive lanes hold garbage (NaN), which must not matter.
        TraceScene::RayLanes lanes;
        for (int k = 0; k < TraceScene::kPacket; ++k) {
            const bool on = (active >> k) & 1;
            const Ray r = on ? rays[k] : Ray{{NAN, NAN, NAN}, {NAN, NAN, NAN}};
            lanes.ox[k] = r.origin.x, lanes.oy[k] = r.origin.y, lanes.oz[k] = r.origin.z;
            lanes.dx[k] = r.direction.x, lanes.dy[k] = r.direction.y, lanes.dz[k] = r.direction.z;
            lanes.t_max[k] = on ? t_max[k] : NAN;
        }
        bool blocked_lanes[TraceScene::kPacket];
        accel.occluded_packet(lanes, active, blocked_lanes);
        for (int k = 0; k < TraceScene::kPacket; ++k) {
            EXPECT_EQ(blocked[k], blocked_lanes[k]) << batch << " " << k;
            if (!((active >> k) & 1)) {
                EXPECT_FALSE(h[k]);
                EXPECT_FALSE(blocked[k]);
                continue;
            }
            const auto one = accel.intersect(rays[k]);
            ASSERT_EQ(one.has_value(), h[k].has_value()) << batch << " " << k;
            EXPECT_EQ(accel.occluded(rays[k], t_max[k]), blocked[k]) << batch << " " << k;
            blocked_count += blocked[k];
            if (!one) continue;
            ++hits;
            EXPECT_EQ(one->object, h[k]->object);
            EXPECT_EQ(one->primitive, h[k]->primitive);
            EXPECT_NEAR(one->t, h[k]->t, 1e-5f * std::max(1.0f, one->t));
            expect_near(one->p, h[k]->p, 1e-4f);
            expect_near(one->n, h[k]->n, 1e-4f);
        }
    }
    // The rays met the geometry often, and the shadow queries found blockers and free paths.
    EXPECT_GT(hits, 500);
    EXPECT_GT(blocked_count, 200);
    EXPECT_LT(blocked_count, 2500);
}

TEST(TracePackets, PacketHitsAreTheSingleRayHitsBitForBit) {
    // intersect_packet builds the hits of its mesh lanes eight at a time (structure of arrays) and
    // finds the roots of the exact spheres four lanes at a time; intersect does both one at a time. Where Embree
    // reports the same distance and barycentrics for a ray both ways, every field of the hit must be the same float,
    // bit for bit: point, error bound, normals, shadow-terminator points, texture coordinates.
    const Scene s = packet_scene();
    const TraceScene accel(s);
    Uniform uniform{777};
    const auto same = [](Vec3 a, Vec3 b) {
        return std::bit_cast<std::array<std::uint32_t, 3>>(a) == std::bit_cast<std::array<std::uint32_t, 3>>(b);
    };
    int compared = 0, on_mesh = 0, on_sphere = 0, with_uv = 0, mesh_hits = 0;
    for (int batch = 0; batch < 300; ++batch) {
        Ray rays[TraceScene::kPacket];
        const Vec3 eye{uniform() * 6 - 3, uniform() * 3, uniform() * 6 - 3};
        const Vec3 centre = normalize(Vec3{uniform() - 0.5f, uniform() - 0.7f, uniform() - 0.5f});
        for (auto& r : rays) {
            const Vec3 jitter{uniform() - 0.5f, uniform() - 0.5f, uniform() - 0.5f};
            r = {batch % 3 ? eye : Vec3{uniform() * 6 - 3, uniform() * 3, uniform() * 6 - 3},
                 normalize(batch % 3 ? centre + jitter * 0.2f : jitter)};
        }
        const unsigned all = (1u << TraceScene::kPacket) - 1;
        const unsigned active = batch % 4 ? all : static_cast<unsigned>(uniform() * static_cast<float>(all + 1));
        std::optional<SurfaceHit> h[TraceScene::kPacket];
        accel.intersect_packet(rays, active, h);
        for (int k = 0; k < TraceScene::kPacket; ++k) {
            if (!h[k]) continue;
            const bool sphere = s.objects[h[k]->object].sphere_radius > 0;
            mesh_hits += !sphere;
            const auto one = accel.intersect(rays[k]);
            ASSERT_TRUE(one);
            // The roots of the exact spheres are ours both ways (four lanes at a time in a packet).
            if (sphere && one->object == h[k]->object)
                EXPECT_EQ(std::bit_cast<std::uint32_t>(one->t), std::bit_cast<std::uint32_t>(h[k]->t))
                    << batch << " " << k;
            if (std::bit_cast<std::uint32_t>(one->t) != std::bit_cast<std::uint32_t>(h[k]->t) ||
                !same(one->barycentric, h[k]->barycentric) || one->primitive != h[k]->primitive ||
                one->object != h[k]->object)
                continue; // Embree's packet and single-ray kernels rounded differently
            ++compared;
            sphere ? ++on_sphere : ++on_mesh;
            with_uv += !s.meshes[s.objects[h[k]->object].mesh].uvs.empty() && !sphere;
            EXPECT_TRUE(same(one->p, h[k]->p)) << batch << " " << k;
            EXPECT_TRUE(same(one->p_error, h[k]->p_error)) << batch << " " << k;
            EXPECT_TRUE(same(one->ng, h[k]->ng)) << batch << " " << k;
            EXPECT_TRUE(same(one->n, h[k]->n)) << batch << " " << k;
            EXPECT_TRUE(same(one->p_smooth[0], h[k]->p_smooth[0])) << batch << " " << k;
            EXPECT_TRUE(same(one->p_smooth[1], h[k]->p_smooth[1])) << batch << " " << k;
            EXPECT_EQ(one->uv.x, h[k]->uv.x);
            EXPECT_EQ(one->uv.y, h[k]->uv.y);
            EXPECT_EQ(one->uv_per_area, h[k]->uv_per_area);
            EXPECT_TRUE(same(one->frame.tangent, h[k]->frame.tangent));
            EXPECT_EQ(one->frame.sign, h[k]->frame.sign);
        }
    }
    // Most rays get the same distance and barycentrics both ways, on meshes (the teapot, the
    // floors, the textured quad) and on the exact spheres.
    EXPECT_GT(on_mesh, mesh_hits / 2);
    EXPECT_GT(on_mesh, 1000);
    EXPECT_GT(on_sphere, 100);
    EXPECT_GT(with_uv, 20);
}

TEST(TracePackets, PinholeLanesAreCameraRaysBitForBit) {
    // A block's camera rays are generated eight lanes at a time (pinhole_direction over f32x8);
    // camera_ray gives one. Same directions, bit for bit, over random cameras and positions.
    Uniform uniform{99};
    for (int cam_index = 0; cam_index < 50; ++cam_index) {
        Scene s;
        s.camera.position = {uniform() * 20 - 10, uniform() * 10, uniform() * 20 - 10};
        s.camera.look_at = {uniform() * 2 - 1, uniform(), uniform() * 2 - 1};
        s.camera.fov = radians(10 + 150 * uniform());
        const int width = 1 + static_cast<int>(uniform() * 2000), height = 1 + static_cast<int>(uniform() * 2000);
        const CameraMatrices cm = camera_matrices(s, width, height);
        for (int batch = 0; batch < 20; ++batch) {
            alignas(32) float x[simd::kLanes], y[simd::kLanes];
            for (int k = 0; k < simd::kLanes; ++k) {
                x[k] = static_cast<float>(static_cast<int>(uniform() * static_cast<float>(width))) + 0.5f;
                y[k] = uniform() * static_cast<float>(height);
            }
            simd::f32x8 dx, dy, dz;
            detail::pinhole_direction(cm, simd::load(x), simd::load(y), width, height, dx, dy, dz);
            for (int k = 0; k < simd::kLanes; ++k) {
                const Ray r = camera_ray(s.camera, cm, x[k], y[k], width, height);
                EXPECT_EQ(std::bit_cast<std::uint32_t>(r.direction.x), std::bit_cast<std::uint32_t>(dx[k]));
                EXPECT_EQ(std::bit_cast<std::uint32_t>(r.direction.y), std::bit_cast<std::uint32_t>(dy[k]));
                EXPECT_EQ(std::bit_cast<std::uint32_t>(r.direction.z), std::bit_cast<std::uint32_t>(dz[k]));
                EXPECT_NEAR(length(r.direction), 1.0f, 1e-6f);
            }
        }
    }
}

TEST(TracePackets, SamePictureAsOneRayAtATime) {
    // The whole frame both ways (4x4 packets and single rays), with soft shadows, environment
    // light, mirror, glass and several samples per pixel: the same picture up to float rounding.
    const Scene s = packet_scene();
    RenderOptions o = opts(61, 43); // not a multiple of the tile or block size: partial blocks
    o.spp = 2;
    o.light_samples = 2;
    o.max_depth = 5;
    const TraceScene accel(s);
    const auto [single, packets] = single_and_packet_pictures(accel, s, o, true);
    // The picture is not trivial: lit and dark pixels, full and partial coverage.
    float lo = INFINITY, hi = 0;
    for (const Rgb& p : single.pixels) lo = std::min(lo, luminance(p)), hi = std::max(hi, luminance(p));
    EXPECT_GT(hi - lo, 0.3f);
    // render_trace takes the packet path.
    EXPECT_EQ(std::memcmp(render_trace(accel, s, o).pixels.data(), packets.pixels.data(),
                          packets.pixels.size() * sizeof(Rgb)),
              0);
    // One sample through each pixel centre: the packets' camera rays come from pinhole lanes and
    // the soft light and the environment still draw their random numbers.
    o.spp = 1;
    single_and_packet_pictures(accel, s, o, true);
}
