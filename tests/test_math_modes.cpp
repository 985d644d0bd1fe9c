// The fast functions change the pictures by less than their documented error bounds allow
// (docs/theory.md#fast-math): every gallery scene, rasterized and ray traced at a small size,
// with fast and with exact math, developed by its own sensor settings, compares at PSNR >= 60 dB.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "shade/compare.h"
#include "shade/geometry.h"
#include "shade/io.h"
#include "shade/raster.h"
#include "shade/trace.h"

namespace shade {
namespace {

const std::filesystem::path kGallery = std::filesystem::path(SHADE_TEST_DATA) / ".." / ".." / "scenes" / "gallery";

double psnr_fast_vs_exact(const Scene& scene, RenderOptions opt) {
    opt.math = MathMode::fast;
    const Film fast = opt.renderer == Renderer::raster ? render_raster(scene, opt) : render_trace(scene, opt);
    opt.math = MathMode::exact;
    const Film exact = opt.renderer == Renderer::raster ? render_raster(scene, opt) : render_trace(scene, opt);
    return compare_images(develop(exact, opt.sensor), develop(fast, opt.sensor), 1).psnr;
}

TEST(MathModes, GalleryFastEqualsExactAbove60dB) {
    // Some gallery scenes use ../shared/assets (models, environment maps): without it they are
    // skipped, the others still compared.
    const bool have_assets = std::filesystem::exists(SHADE_ASSETS);
    int scenes = 0, differing = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kGallery)) {
        if (entry.path().extension() != ".json") continue;
        RenderOptions opt;
        Scene scene;
        try {
            scene = load_scene(entry.path(), opt);
        } catch (const std::exception& e) {
            if (have_assets) throw;
            std::printf("%-24s skipped: the shared assets are not at %s (%s)\n", entry.path().stem().string().c_str(),
                        SHADE_ASSETS, e.what());
            continue;
        }
        // Small and quick: about 64 pixels high, one sample, few shadow samples.
        opt.width = std::max(8, 64 * opt.width / opt.height);
        opt.height = 64;
        opt.spp = 1;
        opt.light_samples = 2;
        opt.max_depth = std::min(opt.max_depth, 4);
        for (Renderer r : {Renderer::raster, Renderer::trace}) {
            opt.renderer = r;
            const double psnr = psnr_fast_vs_exact(scene, opt);
            const std::string what =
                entry.path().stem().string() + " " + std::string(kRendererNames[static_cast<int>(r)]);
            EXPECT_GE(psnr, 60.0) << what;
            std::printf("%-24s fast vs exact: PSNR %.1f dB\n", what.c_str(), psnr);
            differing += !std::isinf(psnr);
        }
        ++scenes;
    }
    EXPECT_GE(scenes, have_assets ? 10 : 8);
    // The switch takes effect: some pictures differ (by less than the bound).
    EXPECT_GT(differing, 0);
}

// The rasterizer's batch kernel (fast) against its scalar path (exact) on every combination the
// kernel takes: per-pixel, per-vertex and per-face shading (the lecture's flat lights each face,
// OpenGL's takes its provoking vertex's colour), both equations, Phong and Blinn-Phong, back
// faces culled or lit two-sided or one-sided, every light type, an emitting material seen from
// behind.
TEST(MathModes, RasterBatchesEqualTheScalarPath) {
    Scene s;
    s.camera.position = {2.5f, 2.0f, 3.5f};
    s.camera.look_at = {0, 0.4f, 0};
    s.camera.fov = radians(45);
    s.ambient = {0.05f, 0.05f, 0.05f};
    s.lights.push_back(DirectionalLight{normalize(Vec3{-0.3f, -1, -0.5f}),
                                        {{0.1f, 0.1f, 0.1f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}}});
    s.lights.push_back(PointLight{{-2, 2, 2}, {1, 0, 0.05f}, {{0.05f, 0, 0}, {1, 0.8f, 0.6f}, {1, 0.8f, 0.6f}}});
    SpotLight spot;
    spot.position = {0, 3, 1};
    spot.direction = normalize(Vec3{0, -3, -1});
    spot.cutoff = radians(30);
    spot.inner_cutoff = radians(20);
    spot.exponent = 8;
    s.lights.push_back(spot);
    Material m;
    m.diffuse = m.ambient = {0.6f, 0.5f, 0.4f};
    m.specular = {0.5f, 0.5f, 0.5f};
    m.shininess = 60;
    m.emission = {0.05f, 0.0f, 0.1f};
    s.materials.push_back(m);
    s.meshes.push_back(make_teapot(6));
    s.objects.push_back({"teapot", 0, 0, {}, 0});
    int differing = 0;
    for (ReflectionModel model : {ReflectionModel::phong, ReflectionModel::blinn_phong})
        for (ShadingFrequency f : {ShadingFrequency::phong, ShadingFrequency::gouraud, ShadingFrequency::flat})
            for (LightingEquation eq : {LightingEquation::lecture, LightingEquation::opengl})
                for (int sides = 0; sides < 3; ++sides) {
                    s.materials[0].model = model;
                    RenderOptions opt;
                    opt.width = 64, opt.height = 48, opt.spp = 2;
                    opt.shading = f;
                    opt.lighting = eq;
                    opt.cull = sides == 0 ? CullMode::back : CullMode::none;
                    opt.two_sided = sides != 2;
                    opt.math = MathMode::fast;
                    const Film fast = render_raster(s, opt);
                    opt.math = MathMode::exact;
                    const Film exact = render_raster(s, opt);
                    const ImageDifference d = compare_images(exact, fast, 1);
                    EXPECT_LT(d.max_error, 1e-3) << static_cast<int>(model) << " " << static_cast<int>(f) << " "
                                                 << static_cast<int>(eq) << " " << sides;
                    EXPECT_GE(d.psnr, 60.0);
                    differing += d.max_error > 0;
                }
    EXPECT_GT(differing, 0);
}

} // namespace
} // namespace shade
