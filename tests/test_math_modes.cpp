// The fast functions change the pictures by less than their documented error bounds allow
// (docs/theory.md#fast-math): every gallery scene, rasterized and ray traced at a small size,
// with fast and with exact math, developed by its own sensor settings, compares at PSNR >= 60 dB.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "shade/compare.h"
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
    int scenes = 0, differing = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kGallery)) {
        if (entry.path().extension() != ".json") continue;
        RenderOptions opt;
        const Scene scene = load_scene(entry.path(), opt);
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
    EXPECT_GE(scenes, 10);
    // The switch takes effect: some pictures differ (by less than the bound).
    EXPECT_GT(differing, 0);
}

} // namespace
} // namespace shade
