// Image metrics against hand-computed values, and the scene overrides behind `--set` and
// `shade grid --vary`, and the debug views against the shading core.
#include <gtest/gtest.h>

#include "shade/compare.h"
#include "shade/io.h"
#include "shade/raster.h"
#include "shade/trace.h"

using namespace shade;

TEST(Compare, RmsePsnrMaxByHand) {
    Film a(2, 1), b(2, 1);
    a.pixels = {{0.5f, 0.5f, 0.5f}, {1, 0, 0}};
    b.pixels = {{0.5f, 0.5f, 0.5f}, {0.7f, 0, 0.4f}};
    // Errors: 0,0,0, 0.3,0,0.4 -> mean square (0.09 + 0.16) / 6.
    const ImageDifference d = compare_images(a, b, 1);
    EXPECT_NEAR(d.rmse, std::sqrt(0.25 / 6), 1e-7);
    EXPECT_NEAR(d.psnr, 20 * std::log10(1 / std::sqrt(0.25 / 6)), 1e-5);
    EXPECT_NEAR(d.max_error, 0.4, 1e-7);
    const ImageDifference same = compare_images(a, a, 1);
    EXPECT_EQ(same.rmse, 0);
    EXPECT_TRUE(std::isinf(same.psnr));
    EXPECT_NEAR(same.ssim, 1.0, 1e-12);
    EXPECT_THROW(compare_images(a, Film(3, 1), 1), std::invalid_argument);
}

TEST(Compare, DisplayImagesByTheirValuesAlphaLeftOut) {
    // The same numbers as RmsePsnrMaxByHand as display values, the test image with an alpha
    // channel (straight, 4 values a pixel) that must not count.
    DisplayImage a, b;
    a.width = b.width = 2;
    a.height = b.height = 1;
    a.values = {0.5f, 0.5f, 0.5f, 1, 0, 0};
    b.has_alpha = true;
    b.values = {0.5f, 0.5f, 0.5f, 0.25f, 0.7f, 0, 0.4f, 0.0f};
    const ImageDifference d = compare_images(a, b, 1);
    EXPECT_NEAR(d.rmse, std::sqrt(0.25 / 6), 1e-7);
    EXPECT_NEAR(d.max_error, 0.4, 1e-7);
    DisplayImage c = a;
    c.width = 1;
    c.height = 2;
    EXPECT_THROW(compare_images(a, c, 1), std::invalid_argument);
}

TEST(Compare, SsimOfConstantImagesIsTheLuminanceTerm) {
    // Two constant 16x16 images: no variance, so SSIM = (2 ma mb + C1) / (ma^2 + mb^2 + C1).
    Film a(16, 16), b(16, 16);
    for (Rgb& c : a.pixels) c = {0.4f, 0.4f, 0.4f};
    for (Rgb& c : b.pixels) c = {0.6f, 0.6f, 0.6f};
    const double c1 = 0.0001, ma = luminance({0.4f, 0.4f, 0.4f}), mb = luminance({0.6f, 0.6f, 0.6f});
    EXPECT_NEAR(compare_images(a, b, 1).ssim, (2 * ma * mb + c1) / (ma * ma + mb * mb + c1), 1e-6);
}

TEST(Compare, SsimOfASmallImageByHand) {
    // Smaller than the window: one uniform window. a = (0, 1), b = (0, 0.5) in luminance (grey).
    Film a(2, 1), b(2, 1);
    a.pixels = {{0, 0, 0}, {1, 1, 1}};
    b.pixels = {{0, 0, 0}, {0.5f, 0.5f, 0.5f}};
    const double ma = 0.5, mb = 0.25, va = 0.25, vb = 0.0625, cov = 0.125, c1 = 1e-4, c2 = 9e-4;
    const double expect = (2 * ma * mb + c1) * (2 * cov + c2) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
    EXPECT_NEAR(compare_images(a, b, 1).ssim, expect, 1e-6);
}

TEST(Compare, SsimFallsWithNoise) {
    Film a(32, 32), b(32, 32), c(32, 32);
    for (int i = 0; i < 32 * 32; ++i) {
        const float v = 0.5f + 0.4f * std::sin(i * 0.37f);
        a.pixels[i] = {v, v, v};
        b.pixels[i] = a.pixels[i] + Rgb{1, 1, 1} * (0.02f * ((i * 7919) % 13 - 6) / 6.0f);
        c.pixels[i] = a.pixels[i] + Rgb{1, 1, 1} * (0.2f * ((i * 7919) % 13 - 6) / 6.0f);
    }
    const double sb = compare_images(a, b, 1).ssim, sc = compare_images(a, c, 1).ssim;
    EXPECT_LT(sb, 1.0);
    EXPECT_GT(sb, sc);
}

TEST(Compare, HeatmapRamp) {
    Film a(3, 1), b(3, 1);
    b.pixels = {{0, 0, 0}, {0.5f, 0, 0}, {0, 0, 1}};
    const DisplayImage h = difference_heatmap(a, b, 1);
    ASSERT_EQ(h.values.size(), 9u);
    EXPECT_FALSE(h.has_alpha);
    const auto px = [&](int i) { return Rgb{h.values[3 * i], h.values[3 * i + 1], h.values[3 * i + 2]}; };
    EXPECT_EQ(px(0), (Rgb{0, 0, 0}));            // no error: black
    EXPECT_EQ(px(2), (Rgb{1, 1, 1}));            // the scale: white
    EXPECT_GT(px(1).x, px(1).z);                 // half way: red
    EXPECT_EQ(px(1), (Rgb{0.8f, 0.05f, 0.05f})); // exactly the ramp's middle stop, as a display value
    // Display images give the same map as the films with the same numbers.
    DisplayImage da, db;
    da.width = db.width = 3;
    da.height = db.height = 1;
    da.values.assign(9, 0.0f);
    db.values = {0, 0, 0, 0.5f, 0, 0, 0, 0, 1};
    EXPECT_EQ(difference_heatmap(da, db, 1).values, h.values);
}

TEST(Overrides, SetFieldsBeforeLoading) {
    const char* text = R"({"materials": {"m": {"shininess": 8}}, "lights": [{"type": "point"}],
                          "objects": [{"shape": "box", "material": "m"}]})";
    RenderOptions o;
    const Scene s = parse_scene(text, "s.json", SHADE_TEST_DATA, o, nullptr,
                                {{"materials.m.shininess", "64"},
                                 {"materials.m.specular", "[1, 0.5, 0]"},
                                 {"lights.0.intensity", "3"},
                                 {"render.shading", "gouraud"},
                                 {"image.width", "33"}});
    EXPECT_EQ(s.materials[0].shininess, 64);
    EXPECT_EQ(s.materials[0].specular, (Rgb{1, 0.5f, 0}));
    EXPECT_EQ(std::get<PointLight>(s.lights[0]).color.diffuse, (Rgb{3, 3, 3}));
    EXPECT_EQ(o.shading, ShadingFrequency::gouraud);
    EXPECT_EQ(o.width, 33);
    EXPECT_THROW(parse_scene(text, "s.json", SHADE_TEST_DATA, o, nullptr, {{"lights.5.intensity", "1"}}), InputError);
    EXPECT_THROW(parse_scene(text, "s.json", SHADE_TEST_DATA, o, nullptr, {{"materials.m.shininess.x", "1"}}),
                 InputError);
    EXPECT_THROW(parse_scene(text, "s.json", SHADE_TEST_DATA, o, nullptr, {{"materials.m.shininess", "shiny"}}),
                 InputError);
    EXPECT_THROW(parse_scene(text, "s.json", SHADE_TEST_DATA, o, nullptr, {{"materials..x", "1"}}), InputError);
}

TEST(DebugViews, TermsSumToThePictureAndNormalsAreExact) {
    // The four radiance views of the rasterizer's (unshadowed) model add up to the Phong-shaded
    // picture, pixel by pixel: two code paths, one answer.
    Scene s;
    s.camera.position = {0.5f, 1, 4};
    s.ambient = {0.1f, 0.1f, 0.1f};
    s.environment.color = {0.2f, 0.3f, 0.4f}; // it lights the surface: its terms are in the views too
    s.lights.push_back(DirectionalLight{normalize(Vec3{-1, -1, -1}), {}});
    PointLight p;
    p.position = {2, 2, 2};
    p.color.ambient = {0.05f, 0.05f, 0.05f};
    s.lights.push_back(p);
    Material m;
    m.emission = {0.02f, 0, 0};
    m.specular = {0.5f, 0.5f, 0.5f};
    s.materials.push_back(m);
    s.meshes.push_back(make_sphere(1, 48));
    s.objects.push_back({"ball", 0, 0, {}, 0});
    RenderOptions o;
    o.width = o.height = 48;
    const std::vector<Aov> views = {Aov::diffuse, Aov::specular, Aov::ambient, Aov::emission, Aov::normal, Aov::ndotl};
    const std::vector<AovImage> aov = render_aovs(s, o, views);
    ASSERT_EQ(aov.size(), 7u); // ndotl: one per light
    EXPECT_EQ(aov[5].name, "ndotl.light0");
    EXPECT_EQ(aov[6].name, "ndotl.light1");
    const Film picture = render_raster(s, o);
    int compared = 0;
    for (int y = 1; y < 47; ++y)
        for (int x = 1; x < 47; ++x) {
            bool interior = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) interior &= picture.alpha[(y + dy) * 48 + x + dx] == 1.0f;
            if (!interior) continue;
            const std::size_t i = static_cast<std::size_t>(y) * 48 + x;
            Rgb sum{0, 0, 0};
            for (int k = 0; k < 4; ++k) sum += std::get<Film>(aov[k].image).pixels[i]; // the terms: radiance
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(sum[c], picture.pixels[i][c], 2e-3f) << x << "," << y;
            const ValueImage& normal = std::get<ValueImage>(aov[4].image); // plain values
            EXPECT_NEAR(length(normal.rgb(i)), 1.0f, 1e-3f);               // unit normals
            ++compared;
        }
    EXPECT_GT(compared, 500);
}

TEST(DebugViews, ValueViewsAreStoredAsTheirValues) {
    // A hand-made normal view, 3 x 1: two covered pixels (one at half coverage, premultiplied)
    // and an uncovered one. The display image is (n + 1) / 2 itself (no sRGB decode and encode on
    // the way), and the PNG holds its 8-bit codes.
    ValueImage normal(3, 1, {"x", "y", "z"});
    const Rgb n0{0.48f, 0.6f, 0.64f}, n1{0, 0, -1};
    normal.values = {n0.x, n0.y, n0.z, 0, 0, -0.5f, 0.3f, 0.3f, 0.3f};
    normal.coverage = {1, 0.5f, 0};
    const DisplayImage img = aov_display_image("normal", normal);
    ASSERT_EQ(img.values.size(), 9u);
    EXPECT_FALSE(img.has_alpha);
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(img.values[c], (n0[c] + 1) * 0.5f);
        EXPECT_FLOAT_EQ(img.values[3 + c], (n1[c] + 1) * 0.5f);
        EXPECT_EQ(img.values[6 + c], 0.0f); // uncovered: black
    }
    const std::vector<std::uint8_t> bytes = quantize8(img, false);
    EXPECT_EQ(bytes[0], 189); // 0.74 * 255 = 188.7
    EXPECT_EQ(bytes[1], 204); // 0.8 * 255
    EXPECT_EQ(bytes[2], 209); // 0.82 * 255 = 209.1
    // Depth: nearest covered pixel black, farthest white; values outside [0, 1] clamped.
    ValueImage depth(3, 1, {"depth"});
    depth.values = {2, 3, 4};
    const DisplayImage d = aov_display_image("depth", depth);
    EXPECT_EQ(d.values, (std::vector<float>{0, 0, 0, 0.5f, 0.5f, 0.5f, 1, 1, 1})); // one channel: grey
    ValueImage ndotl(4, 1, {"ndotl"});
    ndotl.values = {1.5f, -1, NAN, 0.25f};
    const DisplayImage l = aov_display_image("ndotl.light0", ndotl);
    EXPECT_EQ(l.values, (std::vector<float>{1, 1, 1, 0, 0, 0, 0, 0, 0, 0.25f, 0.25f, 0.25f}));
    // Three channels, clamped each; a value image of another channel count is refused.
    ValueImage fresnel(1, 1, {"r", "g", "b"});
    fresnel.values = {0.9f, 1.2f, -0.1f};
    EXPECT_EQ(aov_display_image("fresnel", fresnel).values, (std::vector<float>{0.9f, 1, 0}));
    EXPECT_THROW(ValueImage(1, 1, {"u", "v"}), std::invalid_argument);
}
