// The environment as a light (docs/theory.md#environment-lighting): the prefiltered irradiance
// against brute-force integration of the environment, a Lambert albedo in a uniform environment
// against albedo x L in all three renderers, and on the shared Blender HDRIs the rasterizer's
// Lambert sphere against independently integrated irradiance and the path tracer's direct light.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "shade/io.h"
#include "shade/path.h"
#include "shade/raster.h"
#include "shade/trace.h"
#include "test_util.h"

using namespace shade;
using namespace shade::test;

namespace {

// E(n) / pi by summing every texel of the image (its centre direction, its exact solid angle),
// independent of the prefiltering code: no downsampling, no lobe cut, no map.
class BruteIrradiance {
  public:
    explicit BruteIrradiance(const EnvironmentImage& img) : m_img(img) {
        for (int y = 0; y < img.height; ++y) {
            const double t0 = kPi * y / img.height, t1 = kPi * (y + 1) / img.height,
                         theta = kPi * (y + 0.5) / img.height;
            const float sa = static_cast<float>((std::cos(t0) - std::cos(t1)) * 2 * kPi / img.width);
            for (int x = 0; x < img.width; ++x) {
                const double phi = (x + 0.5) / img.width * 2 * kPi - kPi;
                m_dirs.push_back({static_cast<float>(std::sin(theta) * std::sin(phi)),
                                  static_cast<float>(std::cos(theta)),
                                  static_cast<float>(-std::sin(theta) * std::cos(phi))});
                m_weighted.push_back(img.texels[static_cast<std::size_t>(y) * img.width + x] * (sa / kPi));
            }
        }
    }
    Rgb operator()(Vec3 n) const {
        Rgb sum{0, 0, 0};
        for (std::size_t i = 0; i < m_dirs.size(); ++i) {
            const float c = dot(n, m_dirs[i]);
            if (c > 0) sum += m_weighted[i] * c;
        }
        return sum;
    }

  private:
    const EnvironmentImage& m_img;
    std::vector<Vec3> m_dirs;
    std::vector<Rgb> m_weighted;
};

// A synthetic environment: a sky gradient, a small bright "sun" and a coloured patch.
std::shared_ptr<EnvironmentImage> synthetic(int w, int h) {
    auto img = std::make_shared<EnvironmentImage>();
    img->width = w;
    img->height = h;
    img->texels.resize(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Rgb c{0.2f + 0.8f * (1 - float(y) / h), 0.3f, 0.5f * float(x) / w};
            if (std::abs(x - w / 3) <= 1 && std::abs(y - h / 4) <= 1) c += Rgb{200, 180, 150};
            if (x > w / 2 && x < w / 2 + w / 8 && y > h / 2) c += Rgb{0, 2, 0};
            img->texels[static_cast<std::size_t>(y) * w + x] = c;
        }
    return img;
}

std::vector<Vec3> test_normals(int n) {
    std::vector<Vec3> out;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < n; ++i) {
        const float z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(std::max(0.0f, 1 - z * z));
        out.push_back({r * std::cos(phi), z, r * std::sin(phi)});
    }
    out.push_back({0, 1, 0});
    out.push_back({0, -1, 0});
    return out;
}

float rel_error(Rgb a, Rgb b) {
    float e = 0;
    for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(a[c] - b[c]) / std::max(b[c], 1e-6f));
    return e;
}

Scene sphere_scene(const Environment& env, float kd) {
    Scene s;
    s.camera.position = {0, 0, 4};
    s.camera.fov = radians(35);
    s.environment = env;
    add_object(s, make_sphere(1, 96), add_material(s, lambert(kd)), {}, 1.0f);
    return s;
}

RenderOptions opts(Renderer r, int size, int spp) {
    RenderOptions o;
    o.width = o.height = size;
    o.spp = spp;
    o.renderer = r;
    o.max_depth = 0;
    return o;
}

std::filesystem::path hdri_dir() { return std::filesystem::path(SHADE_ASSETS) / "hdri" / "blender"; }

} // namespace

TEST(EnvironmentLighting, UniformEnvironmentGivesItsRadianceForEveryNormalAndExponent) {
    Environment env;
    env.color = {0.5f, 1, 2};
    env.intensity = 1.5f;
    const EnvironmentLighting el(env);
    for (Vec3 n : test_normals(20)) {
        expect_near(el.irradiance(n), Rgb{0.75f, 1.5f, 3}, 1e-6f);
        for (float e : {0.0f, 3.0f, 500.0f, 1e5f}) expect_near(el.radiance(n, e), Rgb{0.75f, 1.5f, 3}, 1e-6f);
    }
    // A uniform image is its radiance too (the quadrature is normalised).
    Environment img;
    auto u = std::make_shared<EnvironmentImage>();
    u->width = 64, u->height = 32;
    u->texels.assign(64 * 32, Rgb{0.25f, 0.5f, 1});
    img.image = u;
    const EnvironmentLighting li(img);
    for (Vec3 n : test_normals(20)) {
        expect_near(li.irradiance(n), Rgb{0.25f, 0.5f, 1}, 1e-5f);
        for (float e : {0.0f, 7.0f, 300.0f, 5000.0f}) expect_near(li.radiance(n, e), Rgb{0.25f, 0.5f, 1}, 1e-5f);
    }
}

TEST(EnvironmentLighting, IrradianceMapMatchesBruteForceIntegration) {
    Environment env;
    env.image = synthetic(256, 128);
    env.rotation = radians(30.0f);
    const EnvironmentLighting el(env);
    const BruteIrradiance brute(*env.image);
    float worst = 0;
    for (Vec3 n : test_normals(300)) {
        // The rotation turns the image: the world normal n sees the image at R^-1 n.
        const Rgb exact = brute(environment_to_image(env, n));
        worst = std::max(worst, rel_error(el.irradiance(n), exact));
    }
    EXPECT_LT(worst, 0.01f);
}

TEST(EnvironmentLighting, GlossyMapIsTheLobeMean) {
    // The Phong-lobe mean of a smooth environment L(w) = 1 + w.a about r: (e + 1)/(2 pi) int
    // (r.w)^e (1 + w.a) dw over the hemisphere about r = 1 + (e + 1)/(e + 2) r.a.
    auto img = std::make_shared<EnvironmentImage>();
    img->width = 512, img->height = 256;
    const Vec3 a = normalize(Vec3{0.3f, 0.8f, -0.5f}) * 0.9f;
    for (int y = 0; y < img->height; ++y)
        for (int x = 0; x < img->width; ++x) {
            const Vec3 w = environment_direction({(x + 0.5f) / img->width, (y + 0.5f) / img->height});
            const float l = 1 + dot(w, a);
            img->texels.push_back({l, l, l});
        }
    Environment env;
    env.image = img;
    const EnvironmentLighting el(env);
    // At the maps' own exponents the quadrature's error only; between them, the interpolation's
    // (in log e, theory.md#environment-lighting), both against the environment's mean 1.
    for (float e : {0.0f, 1.0f, 4.0f, 64.0f, 1024.0f, 2.0f, 10.0f, 100.0f, 2000.0f})
        for (Vec3 r : test_normals(40)) {
            const bool level = e == 0 || e == 1 || e == 4 || e == 64 || e == 1024;
            const float expected = 1 + (e + 1) / (e + 2) * dot(r, a);
            EXPECT_NEAR(el.radiance(r, e).x, expected, level ? 0.005f : 0.02f) << "e " << e;
        }
}

TEST(EnvironmentLighting, LambertInUniformEnvironmentIsAlbedoTimesRadianceInAllRenderers) {
    Environment env;
    env.color = {0.8f, 0.5f, 1.2f};
    const float kd = 0.6f;
    const Scene s = sphere_scene(env, kd);
    const Rgb expected = env.color * kd;
    for (Renderer r : {Renderer::raster, Renderer::trace, Renderer::path}) {
        RenderOptions o = opts(r, 24, r == Renderer::raster ? 1 : 16);
        o.light_samples = 64;
        const Film f = r == Renderer::raster  ? render_raster(s, o)
                       : r == Renderer::trace ? render_trace(s, o)
                                              : render_path(s, o);
        Rgb mean{0, 0, 0};
        int n = 0;
        float worst = 0;
        for (std::size_t i = 0; i < f.pixels.size(); ++i) {
            if (f.alpha[i] < 1) continue;
            mean += f.pixels[i];
            ++n;
            worst = std::max(worst, rel_error(f.pixels[i], expected));
        }
        ASSERT_GT(n, 100);
        expect_near(mean / static_cast<float>(n), expected, 0.01f);
        // The rasterizer is exact; the ray tracers are Monte Carlo estimates.
        EXPECT_LT(worst, r == Renderer::raster ? 1e-4f : 0.25f) << kRendererNames[int(r)];
    }
    // illuminate false: the lecture's reflection-only environment leaves a Lambert surface black.
    Scene dark = s;
    dark.environment.illuminate = false;
    for (Renderer r : {Renderer::raster, Renderer::trace}) {
        const RenderOptions o = opts(r, 16, 1);
        const Film f = r == Renderer::raster ? render_raster(dark, o) : render_trace(dark, o);
        for (std::size_t i = 0; i < f.pixels.size(); ++i)
            if (f.alpha[i] == 1) EXPECT_EQ(max_component(f.pixels[i]), 0.0f);
    }
}

class BlenderHdri : public testing::TestWithParam<const char*> {};

TEST_P(BlenderHdri, RasterLambertSphereMatchesExactIrradianceAtEveryPixel) {
    const char* name = GetParam();
    const auto path = hdri_dir() / (std::string(name) + ".exr");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared HDRI " << path;
    {
        Environment env;
        env.image = std::make_shared<EnvironmentImage>(load_environment_image(path));
        const Scene s = sphere_scene(env, 1);
        const RenderOptions o = opts(Renderer::raster, 16, 1);
        const Film f = render_raster(s, o);
        const CameraMatrices cam = camera_matrices(s.camera, 1, s.bounds());
        const BruteIrradiance brute(*env.image);
        float worst = 0;
        int n = 0;
        for (int y = 0; y < o.height; ++y)
            for (int x = 0; x < o.width; ++x) {
                if (f.alpha[static_cast<std::size_t>(y) * o.width + x] < 1) continue;
                // The exact sphere's normal where the pixel centre's ray meets it.
                const Ray ray = camera_ray(s.camera, cam, x + 0.5f, y + 0.5f, o.width, o.height);
                const float b = dot(ray.origin, ray.direction), c = dot(ray.origin, ray.origin) - 1;
                if (b * b - c < 0.05f) continue; // the silhouette, where the mesh and the sphere differ
                const Vec3 p = ray.origin + ray.direction * (-b - std::sqrt(b * b - c));
                worst = std::max(worst, rel_error(f.at(x, y), brute(normalize(p))));
                ++n;
            }
        ASSERT_GT(n, 100);
        EXPECT_LT(worst, 0.03f) << name;
        std::printf("%s: worst relative error %.4f over %d pixels\n", name, worst, n);
    }
}
INSTANTIATE_TEST_SUITE_P(EnvironmentLighting, BlenderHdri,
                         testing::Values("city", "courtyard", "forest", "interior", "night", "studio", "sunrise",
                                         "sunset"));

TEST(EnvironmentLighting, RasterAndPathTracerDirectLightAgreeOnABlenderHdri) {
    const auto path = hdri_dir() / "sunset.exr";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared HDRI " << path;
    Environment env;
    env.image = std::make_shared<EnvironmentImage>(load_environment_image(path));
    const Scene s = sphere_scene(env, 0.5f);
    const Film raster = render_raster(s, opts(Renderer::raster, 16, 1));
    const Film path_film = render_path(s, opts(Renderer::path, 16, 256));
    Rgb a{0, 0, 0}, b{0, 0, 0};
    for (std::size_t i = 0; i < raster.pixels.size(); ++i)
        if (raster.alpha[i] == 1 && path_film.alpha[i] == 1) a += raster.pixels[i], b += path_film.pixels[i];
    EXPECT_LT(rel_error(a, b), 0.01f);
}

TEST(EnvironmentLighting, PbrInAUniformEnvironmentIsTheShadingCoresIntegral) {
    // Under a uniform environment the split sum is exact, so the rasterizer's pbr terms must equal
    // the integral of the shading core's own direct-light pbr term over all directions,
    // (1 / pi) int add_light_direct(colour L, from w) dw, integrated here on a fine grid.
    Environment env;
    env.color = {1, 1, 1};
    const EnvironmentLighting el(env);
    const Vec3 n{0, 0, 1};
    for (float rough : {0.2f, 0.5f, 1.0f})
        for (float metal : {0.0f, 1.0f})
            for (float cos_v : {1.0f, 0.7f, 0.3f}) {
                Material m = black();
                m.model = ReflectionModel::pbr;
                m.base_color = {0.9f, 0.6f, 0.3f};
                m.roughness = rough;
                m.metallic = metal;
                const Vec3 v{std::sqrt(1 - cos_v * cos_v), 0, cos_v};
                ShadingTerms exact{};
                const int nt = 1024, np = 512; // theta in (0, pi/2), phi in (0, 2 pi)
                for (int i = 0; i < nt; ++i) {
                    const float t = (i + 0.5f) * kPi / 2 / nt;
                    for (int j = 0; j < np; ++j) {
                        const float p = (j + 0.5f) * 2 * kPi / np;
                        LightIncidence inc;
                        inc.l = {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
                        const float d_omega = std::sin(t) * (kPi / 2 / nt) * (2 * kPi / np);
                        add_light_direct(exact, m, LightColor{{0, 0, 0}, {1, 1, 1}, {1, 1, 1}}, inc, n, v,
                                         d_omega / kPi);
                    }
                }
                ShadingTerms approx{};
                add_environment_light(approx, m, el, n, v);
                const std::string what = "roughness " + std::to_string(rough) + " metallic " + std::to_string(metal) +
                                         " n.v " + std::to_string(cos_v);
                for (int c = 0; c < 3; ++c) {
                    EXPECT_NEAR(approx.diffuse[c], exact.diffuse[c], 0.01f * exact.diffuse[c] + 1e-4f) << what;
                    EXPECT_NEAR(approx.specular[c], exact.specular[c], 0.03f * exact.specular[c] + 2e-3f) << what;
                }
            }
}
