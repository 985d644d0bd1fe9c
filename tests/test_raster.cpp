// The rasterizer against closed forms and invariants: coverage (watertight, top-left rule),
// the inverse-square cosine law on a plane, the spot cut-off, the three shading frequencies on
// a flat triangle, clipping at the near plane, perspective-correct interpolation, culling,
// two-sided lighting, emission from the front side only, supersampling, and identical output
// for any thread count.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "shade/io.h"
#include "shade/raster.h"

using namespace shade;

namespace {

// A camera straight above the plane y = 0 looking down, +x to the right and -z up in the image;
// pixel (px, py) sees the world point returned by `ground_point`.
Scene top_down_scene(float view_height) {
    Scene s;
    s.camera.type = Camera::Type::orthographic;
    s.camera.position = {0, 10, 0};
    s.camera.look_at = {0, 0, 0};
    s.camera.up = {0, 0, -1};
    s.camera.height = view_height;
    return s;
}
Vec3 ground_point(int px, int py, int size, float view_height) {
    return {((px + 0.5f) / size - 0.5f) * view_height, 0, ((py + 0.5f) / size - 0.5f) * view_height};
}

std::uint32_t add_material(Scene& s, Material m) {
    s.materials.push_back(m);
    return static_cast<std::uint32_t>(s.materials.size() - 1);
}
void add_mesh(Scene& s, Mesh m, std::uint32_t material, Mat4 t = {}) {
    s.meshes.push_back(std::move(m));
    s.objects.push_back({"o", static_cast<std::uint32_t>(s.meshes.size() - 1), material, t});
}
Material lambert_white() {
    Material m;
    m.model = ReflectionModel::lambert;
    m.diffuse = {1, 1, 1};
    m.ambient = {0, 0, 0};
    return m;
}
RenderOptions options(int w, int h, ShadingFrequency f = ShadingFrequency::phong) {
    RenderOptions o;
    o.width = w;
    o.height = h;
    o.shading = f;
    return o;
}

} // namespace

// ---- coverage -----------------------------------------------------------------------------------

TEST(Coverage, SplitQuadCoversEverySampleOnce) {
    for (int spp : {1, 4, 5}) {
        for (bool flip : {false, true}) {
            const Vec2 a{2.3f, 1.1f}, b{20.7f, 1.9f}, c{19.2f, 17.6f}, d{1.5f, 15.3f};
            std::vector<std::array<Vec2, 3>> tris = {{a, b, c}, {a, c, d}};
            if (flip) tris = {{a, c, b}, {a, d, c}};
            const auto counts = coverage_counts(tris, 24, 20, spp);
            int covered = 0;
            for (int c0 : counts) {
                EXPECT_LE(c0, 1);
                covered += c0;
            }
            // Coverage matches the quad's area within its perimeter's worth of samples.
            const float area = 0.5f * std::abs((c.x - a.x) * (d.y - b.y) - (d.x - b.x) * (c.y - a.y));
            EXPECT_NEAR(covered / static_cast<float>(spp), area, 40.0f);
        }
    }
}

TEST(Coverage, JitteredGridMeshIsWatertight) {
    // A 12 x 10 grid of jittered vertices, two triangles per cell: every sample inside the
    // grid's hull is covered exactly once.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
    const int nx = 12, ny = 10;
    const float cell = 3.7f;
    std::vector<Vec2> v;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
            const bool border = i == 0 || j == 0 || i == nx || j == ny;
            v.push_back(
                {2 + i * cell + (border ? 0 : jitter(rng) * cell), 2 + j * cell + (border ? 0 : jitter(rng) * cell)});
        }
    std::vector<std::array<Vec2, 3>> tris;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const Vec2 a = v[j * (nx + 1) + i], b = v[j * (nx + 1) + i + 1], c = v[(j + 1) * (nx + 1) + i + 1],
                       d = v[(j + 1) * (nx + 1) + i];
            tris.push_back({a, b, c});
            tris.push_back({a, c, d});
        }
    const int w = 52, h = 44;
    for (int spp : {1, 16}) {
        const auto counts = coverage_counts(tris, w, h, spp);
        const auto pattern = sample_pattern(spp);
        for (int py = 0; py < h; ++py)
            for (int px = 0; px < w; ++px)
                for (int s = 0; s < spp; ++s) {
                    const float x = px + pattern[s].x, y = py + pattern[s].y;
                    const bool inside = x > 2 && x < 2 + nx * cell && y > 2 && y < 2 + ny * cell;
                    const int c = counts[(static_cast<std::size_t>(py) * w + px) * spp + s];
                    if (inside)
                        EXPECT_EQ(c, 1) << "sample " << px << "," << py << "," << s;
                    else
                        EXPECT_EQ(c, 0) << "sample " << px << "," << py << "," << s;
                }
    }
}

TEST(Coverage, FanAroundAVertexIsWatertight) {
    const Vec2 centre{16.5f, 16.5f}; // on a pixel centre: exactly one triangle must own it
    std::vector<std::array<Vec2, 3>> tris;
    const int n = 17;
    for (int k = 0; k < n; ++k) {
        const float a0 = 2 * kPi * k / n, a1 = 2 * kPi * (k + 1) / n;
        tris.push_back({centre, Vec2{centre.x + 12 * std::cos(a0), centre.y + 12 * std::sin(a0)},
                        Vec2{centre.x + 12 * std::cos(a1), centre.y + 12 * std::sin(a1)}});
    }
    const auto counts = coverage_counts(tris, 34, 34, 1);
    EXPECT_EQ(counts[16 * 34 + 16], 1);
    for (int c : counts) EXPECT_LE(c, 1);
}

TEST(Coverage, TopLeftFillRule) {
    // A square whose edges pass exactly through pixel centres: the top and left edges own
    // their samples, the bottom and right edges do not.
    const Vec2 a{2.5f, 2.5f}, b{6.5f, 2.5f}, c{6.5f, 6.5f}, d{2.5f, 6.5f};
    const std::vector<std::array<Vec2, 3>> tris = {{a, b, c}, {a, c, d}};
    const auto counts = coverage_counts(tris, 10, 10, 1);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x) {
            const bool expect = x >= 2 && x <= 5 && y >= 2 && y <= 5;
            EXPECT_EQ(counts[y * 10 + x], expect ? 1 : 0) << x << "," << y;
        }
}

// The exact rule, written out independently of the renderer: a sample is covered when, for
// each edge a -> b of the triangle turned to positive area (y down), cross(b - a, p - a) > 0, or
// = 0 on a top or left edge; in 128-bit integers of 1/256 pixel, so nothing can overflow.
std::vector<int> reference_coverage(const std::array<Vec2, 3>& tri, int w, int h, int spp) {
    std::vector<int> counts(static_cast<std::size_t>(w) * h * spp, 0);
    using I = __int128;
    I x[3], y[3];
    for (int k = 0; k < 3; ++k) {
        x[k] = std::llround(static_cast<double>(tri[k].x) * 256);
        y[k] = std::llround(static_cast<double>(tri[k].y) * 256);
    }
    const I area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    if (area == 0) return counts;
    if (area < 0) std::swap(x[1], x[2]), std::swap(y[1], y[2]);
    const std::vector<Vec2> pattern = sample_pattern(spp);
    for (int py = 0; py < h; ++py)
        for (int px = 0; px < w; ++px)
            for (int s = 0; s < spp; ++s) {
                const I sx = I{px} * 256 + std::lround(pattern[s].x * 256),
                        sy = I{py} * 256 + std::lround(pattern[s].y * 256);
                bool inside = true;
                for (int k = 0; k < 3 && inside; ++k) {
                    const int j = (k + 1) % 3;
                    const I dx = x[j] - x[k], dy = y[j] - y[k];
                    const I e = dx * (sy - y[k]) - dy * (sx - x[k]);
                    const bool top_left = dy < 0 || (dy == 0 && dx > 0);
                    inside = e > 0 || (e == 0 && top_left);
                }
                if (inside) counts[(static_cast<std::size_t>(py) * w + px) * spp + s] = 1;
            }
    return counts;
}

TEST(Coverage, BlockEvaluationMatchesTheExactRuleOnRandomTriangles) {
    // Tiny, medium, large (edges of ~1000 px: 32-bit blocks crossed by long edges), huge
    // (vertices 30000 px away: blocks in 64-bit lanes) and degenerate triangles (repeated
    // vertices, collinear, needles), with vertices on the 1/256 grid and often on sample
    // positions, and right triangles whose legs run along sample columns and rows, so the fill
    // rule decides, also for whole blocks; an image of partial tiles; several sample patterns.
    std::mt19937 rng(9);
    const int w = 150, h = 90;
    auto coord = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng) / 256.0f; };
    auto on_sample = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng) + 0.5f; };
    for (int spp : {1, 2, 3, 4, 5, 8, 16}) {
        const std::vector<Vec2> pattern = sample_pattern(spp);
        // A coordinate on a sample column (row): a pixel plus a sample's offset on the 1/256 grid.
        auto sample_x = [&](int lo, int hi) {
            const int s = std::uniform_int_distribution<int>(0, spp - 1)(rng);
            return std::uniform_int_distribution<int>(lo, hi)(rng) + std::lround(pattern[s].x * 256) / 256.0f;
        };
        auto sample_y = [&](int lo, int hi) {
            const int s = std::uniform_int_distribution<int>(0, spp - 1)(rng);
            return std::uniform_int_distribution<int>(lo, hi)(rng) + std::lround(pattern[s].y * 256) / 256.0f;
        };
        std::vector<std::array<Vec2, 3>> tris;
        for (int i = 0; i < 16; ++i) {
            const Vec2 c{coord(0, w * 256), coord(0, h * 256)};
            auto near = [&](int r) { return Vec2{c.x + coord(-r, r), c.y + coord(-r, r)}; };
            tris.push_back({near(600), near(600), near(600)});          // tiny
            tris.push_back({near(12000), near(12000), near(12000)});    // medium
            tris.push_back({near(300000), near(300000), near(300000)}); // large
            tris.push_back({Vec2{coord(-7680000, 7680000), coord(-7680000, 7680000)},
                            Vec2{coord(-7680000, 7680000), coord(-7680000, 7680000)},
                            Vec2{coord(-7680000, 7680000), coord(-7680000, 7680000)}}); // huge
            const Vec2 a{on_sample(-5, w + 5), on_sample(-5, h + 5)}, b{on_sample(-5, w + 5), on_sample(-5, h + 5)};
            tris.push_back({a, b, Vec2{on_sample(-5, w + 5), on_sample(-5, h + 5)}}); // edges through samples
            tris.push_back({a, a, b});                                                // two vertices equal
            tris.push_back({a, b, Vec2{2 * b.x - a.x, 2 * b.y - a.y}});               // collinear
            tris.push_back({a, b, Vec2{b.x + 1.0f / 256, b.y}});                      // needle
            // Right triangles with legs along sample columns and rows, long enough that whole
            // blocks lie against them: a right or bottom leg must leave its samples out.
            for (int k = 0; k < 4; ++k) {
                const float x0 = sample_x(-5, w + 5), x1 = sample_x(-5, w + 5);
                const float y0 = sample_y(-5, h + 5), y1 = sample_y(-5, h + 5);
                tris.push_back({Vec2{x0, y0}, Vec2{x1, y0}, k % 2 ? Vec2{x1, y1} : Vec2{x0, y1}});
            }
        }
        for (const auto& tri : tris) {
            const auto got = coverage_counts(std::span(&tri, 1), w, h, spp);
            const auto want = reference_coverage(tri, w, h, spp);
            ASSERT_EQ(got, want) << "spp " << spp << ": (" << tri[0].x << "," << tri[0].y << ") (" << tri[1].x << ","
                                 << tri[1].y << ") (" << tri[2].x << "," << tri[2].y << ")";
        }
    }
}

TEST(Coverage, SamplePattern) {
    const auto one = sample_pattern(1);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].x, 0.5f);
    EXPECT_EQ(one[0].y, 0.5f);
    const auto four = sample_pattern(4);
    EXPECT_EQ(four[0].x, 0.25f);
    EXPECT_EQ(four[3].y, 0.75f);
    for (int n : {2, 3, 5, 7, 12}) {
        const auto p = sample_pattern(n);
        ASSERT_EQ(p.size(), static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) { // one sample per column stratum
            EXPECT_GE(p[i].x, static_cast<float>(i) / n);
            EXPECT_LT(p[i].x, static_cast<float>(i + 1) / n);
            EXPECT_GE(p[i].y, 0.0f);
            EXPECT_LT(p[i].y, 1.0f);
        }
    }
}

// ---- shading against closed forms ---------------------------------------------------------------

TEST(RasterImage, PointLightOnPlaneFollowsInverseSquareCosineLaw) {
    // E = I cos(theta) / d^2 on a Lambert plane with kd = 1 (no 1/pi: the lecture's convention).
    const int size = 48;
    const float view = 8;
    Scene s = top_down_scene(view);
    const Vec3 light{0.7f, 2.0f, -0.3f};
    const float I = 3;
    PointLight pl;
    pl.position = light;
    pl.color = {{0, 0, 0}, {I, I, I}, {0, 0, 0}};
    s.lights.push_back(pl);
    add_mesh(s, make_plane(20), add_material(s, lambert_white()));
    const Film f = render_raster(s, options(size, size));
    for (int py = 0; py < size; ++py)
        for (int px = 0; px < size; ++px) {
            const Vec3 p = ground_point(px, py, size, view);
            const float d = length(light - p);
            const float expect = I * (light.y / d) / (d * d);
            ASSERT_NEAR(f.at(px, py).x, expect, 2e-5f * std::max(1.0f, expect)) << px << "," << py;
        }
}

// Each pixel's three channels and its coverage, at one sample per pixel in an image whose rows
// are not a whole number of eight-pixel vectors: a coloured point light on a tinted Lambert square
// that covers the middle of the view, against E = kd Ld cos(theta) / d^2 per channel, and black
// with zero coverage around it.
TEST(RasterImage, OneSamplePerPixelKeepsEveryChannelAndPixel) {
    const int w = 37, h = 23;
    const float view = 8; // vertical extent; horizontal view * w / h
    Scene s = top_down_scene(view);
    const Vec3 light{0.4f, 1.5f, -0.6f};
    const Rgb ld{2.0f, 1.0f, 0.5f}, kd{0.8f, 0.6f, 0.4f};
    PointLight pl;
    pl.position = light;
    pl.color = {{0, 0, 0}, ld, {0, 0, 0}};
    s.lights.push_back(pl);
    Material m = lambert_white();
    m.diffuse = kd;
    add_mesh(s, make_plane(4), add_material(s, m)); // x, z in [-2, 2]
    const Film f = render_raster(s, options(w, h));
    int covered = 0;
    for (int py = 0; py < h; ++py)
        for (int px = 0; px < w; ++px) {
            const Vec3 p{((px + 0.5f) / w - 0.5f) * view * w / h, 0, ((py + 0.5f) / h - 0.5f) * view};
            const Rgb c = f.at(px, py);
            const float alpha = f.alpha[static_cast<std::size_t>(py) * w + px];
            if (std::abs(p.x) > 2 || std::abs(p.z) > 2) {
                ASSERT_EQ(alpha, 0.0f) << px << "," << py;
                ASSERT_TRUE(c.x == 0 && c.y == 0 && c.z == 0) << px << "," << py;
                continue;
            }
            ++covered;
            ASSERT_EQ(alpha, 1.0f) << px << "," << py;
            const float d = length(light - p), e = (light.y / d) / (d * d);
            const Rgb expect{kd.x * ld.x * e, kd.y * ld.y * e, kd.z * ld.z * e};
            ASSERT_NEAR(c.x, expect.x, 2e-5f) << px << "," << py;
            ASSERT_NEAR(c.y, expect.y, 2e-5f) << px << "," << py;
            ASSERT_NEAR(c.z, expect.z, 2e-5f) << px << "," << py;
        }
    EXPECT_GT(covered, w * h / 8); // the square covers about a sixth of the view
    EXPECT_LT(covered, w * h);
}

TEST(RasterImage, PerspectiveCorrectInterpolationOnATiltedView) {
    // Phong shading interpolates world positions perspective-correctly: a point light on a
    // 2-triangle plane seen from an oblique perspective camera matches the closed form at the
    // ray-plane intersection of every pixel centre (an affine interpolation would not).
    const int w = 64, h = 48;
    Scene s;
    s.camera.position = {3, 4, 5};
    s.camera.look_at = {0, 0, 0};
    s.camera.fov = radians(50);
    const Vec3 light{-0.5f, 1.5f, 0.5f};
    PointLight pl;
    pl.position = light;
    pl.attenuation = {0.2f, 0.1f, 0.5f};
    s.lights.push_back(pl);
    add_mesh(s, make_plane(40), add_material(s, lambert_white()));
    const Film f = render_raster(s, options(w, h));
    // Independent camera rays from the camera basis.
    const Vec3 fwd = normalize(s.camera.look_at - s.camera.position);
    const Vec3 right = normalize(cross(fwd, s.camera.up));
    const Vec3 up = cross(right, fwd);
    const float th = std::tan(s.camera.fov / 2), aspect = static_cast<float>(w) / h;
    int checked = 0;
    for (int py = 0; py < h; ++py)
        for (int px = 0; px < w; ++px) {
            const float sx = (2 * (px + 0.5f) / w - 1) * th * aspect, sy = (1 - 2 * (py + 0.5f) / h) * th;
            const Vec3 dir = normalize(fwd + right * sx + up * sy);
            if (dir.y >= -1e-3f) continue;
            const float t = -s.camera.position.y / dir.y;
            const Vec3 p = s.camera.position + dir * t;
            if (std::abs(p.x) > 19 || std::abs(p.z) > 19) continue;
            const float d = length(light - p);
            const float expect = (light.y / d) / (0.2f + 0.1f * d + 0.5f * d * d);
            ASSERT_NEAR(f.at(px, py).y, expect, 1e-3f * expect + 1e-5f) << px << "," << py;
            ++checked;
        }
    EXPECT_GT(checked, w * h / 3);
}

TEST(RasterImage, SpotIsDarkOutsideItsCutoff) {
    const int size = 64;
    const float view = 6;
    Scene s = top_down_scene(view);
    SpotLight sp;
    sp.position = {0, 3, 0};
    sp.direction = {0, -1, 0};
    sp.cutoff = radians(20);
    sp.exponent = 5;
    s.lights.push_back(sp);
    s.ambient = {0, 0, 0};
    add_mesh(s, make_plane(20), add_material(s, lambert_white()));
    const Film f = render_raster(s, options(size, size));
    int inside = 0, outside = 0;
    for (int py = 0; py < size; ++py)
        for (int px = 0; px < size; ++px) {
            const Vec3 p = ground_point(px, py, size, view);
            const float d = length(sp.position - p);
            const float cos_t = 3 / d;
            const float angle = degrees(std::acos(cos_t));
            if (std::abs(angle - 20) < 0.05f) continue;
            const float v = f.at(px, py).x;
            if (angle > 20) {
                ASSERT_EQ(v, 0.0f) << px << "," << py;
                ++outside;
            } else {
                ASSERT_NEAR(v, std::pow(cos_t, 5.0f) * cos_t / (d * d), 1e-5f);
                ++inside;
            }
        }
    EXPECT_GT(inside, 100);
    EXPECT_GT(outside, 1000);
}

TEST(RasterImage, DirectionalLightDoesNotAttenuate) {
    const int size = 16;
    Scene s = top_down_scene(1000); // a huge plane region: no falloff anywhere
    s.lights.push_back(DirectionalLight{normalize(Vec3{0.3f, -1, 0.2f}), {}});
    add_mesh(s, make_plane(4000), add_material(s, lambert_white()));
    const Film f = render_raster(s, options(size, size));
    const float expect = 1 / length(Vec3{0.3f, -1, 0.2f});
    for (const Rgb& c : f.pixels) EXPECT_NEAR(c.x, expect, 1e-6f);
}

TEST(RasterImage, FlatGouraudPhongAgreeOnAFlatTriangle) {
    // One flat triangle, a directional light, an orthographic camera (constant v): every
    // shading frequency evaluates the same l, n, v and must give the same picture.
    const int size = 40;
    Scene s = top_down_scene(4);
    s.lights.push_back(DirectionalLight{normalize(Vec3{0.2f, -1, 0.4f}), {}});
    s.ambient = {0.1f, 0.1f, 0.1f};
    Material m;
    m.model = ReflectionModel::blinn_phong;
    m.diffuse = {0.6f, 0.3f, 0.2f};
    m.specular = {0.5f, 0.5f, 0.5f};
    m.shininess = 8;
    const std::vector<Vec3> p = {{-1.7f, 0, 1.5f}, {1.8f, 0, 1.2f}, {0.1f, 0, -1.6f}};
    add_mesh(s, build_mesh(p, {{0, {}}, {1, {}}, {2, {}}}, 0), add_material(s, m));
    const Film flat = render_raster(s, options(size, size, ShadingFrequency::flat));
    const Film gouraud = render_raster(s, options(size, size, ShadingFrequency::gouraud));
    const Film phong = render_raster(s, options(size, size, ShadingFrequency::phong));
    int lit = 0;
    for (std::size_t i = 0; i < flat.pixels.size(); ++i) {
        EXPECT_NEAR(flat.pixels[i].x, phong.pixels[i].x, 1e-5f);
        EXPECT_NEAR(gouraud.pixels[i].x, phong.pixels[i].x, 1e-5f);
        EXPECT_NEAR(gouraud.pixels[i].z, phong.pixels[i].z, 1e-5f);
        lit += phong.pixels[i].x > 0;
    }
    EXPECT_GT(lit, 200);
}

TEST(RasterImage, OpenGLFlatShadingUsesTheProvokingVertex) {
    const int size = 24;
    Scene s = top_down_scene(4);
    PointLight pl;
    pl.position = {0.5f, 2, 0.3f};
    s.lights.push_back(pl);
    Material m = lambert_white();
    m.specular = {0.5f, 0.5f, 0.5f};
    m.model = ReflectionModel::blinn_phong;
    const std::uint32_t mat = add_material(s, m);
    const std::vector<Vec3> p = {{-1.5f, 0, 1.5f}, {1.5f, 0, 1.5f}, {0, 0, -1.5f}};
    const std::vector<MeshCorner> c = {{0, Vec3{-0.3f, 1, 0}}, {1, Vec3{0.3f, 1, 0.2f}}, {2, Vec3{0, 1, -0.5f}}};
    add_mesh(s, build_mesh(p, c, 0), mat);
    RenderOptions o = options(size, size, ShadingFrequency::flat);
    o.lighting = LightingEquation::opengl;
    const Film f = render_raster(s, o);
    const LightingEnvironment env{s.ambient, s.lights, LightingEquation::opengl};
    const Rgb provoking = surface_color(m, p[2], normalize(Vec3{0, 1, -0.5f}), {0, 1, 0}, env);
    const Rgb centre = f.at(size / 2, size / 2);
    EXPECT_NEAR(centre.x, provoking.x, 1e-6f);
    // The lecture's flat shading uses the face normal at the centroid instead.
    o.lighting = LightingEquation::lecture;
    const Film g = render_raster(s, o);
    const Rgb at_centroid = surface_color(m, (p[0] + p[1] + p[2]) / 3.0f, {0, 1, 0}, {0, 1, 0},
                                          {s.ambient, s.lights, LightingEquation::lecture});
    EXPECT_NEAR(g.at(size / 2, size / 2).x, at_centroid.x, 1e-6f);
}

TEST(RasterImage, GouraudMissesAHighlightPhongCatches) {
    // A sharp highlight in the middle of a big triangle: lighting only at the vertices
    // (Gouraud) cannot show it; per-pixel lighting (Phong) does.
    const int size = 32;
    Scene s = top_down_scene(4);
    PointLight pl;
    pl.position = {0, 1, 0};
    pl.attenuation = {1, 0, 0};
    s.lights.push_back(pl);
    Material m;
    m.diffuse = {0, 0, 0};
    m.specular = {1, 1, 1};
    m.shininess = 200;
    add_mesh(s, make_plane(6), add_material(s, m));
    const Film g = render_raster(s, options(size, size, ShadingFrequency::gouraud));
    const Film p = render_raster(s, options(size, size, ShadingFrequency::phong));
    EXPECT_GT(p.at(size / 2, size / 2).x, 0.5f);
    EXPECT_LT(g.at(size / 2, size / 2).x, 1e-3f);
}

TEST(RasterImage, BackgroundIsBlackAndSupersamplingAveragesCoverage) {
    // An emissive square whose right edge is at pixel x = 10.5: with a 2x2 grid, pixel 10 is
    // half covered and resolves to exactly half the emission.
    const int size = 16;
    Scene s = top_down_scene(16); // one world unit per pixel
    Material m;
    m.emission = {1, 1, 1};
    m.diffuse = m.ambient = {0, 0, 0};
    const std::uint32_t mat = add_material(s, m);
    // Plane of size 4 spans x in [-2, 2]; move it so its right edge is at world x = 2.5 (pixel 10.5).
    add_mesh(s, make_plane(4), mat, translate({0.5f, 0, 0}));
    RenderOptions o = options(size, size);
    o.spp = 4;
    const Film f = render_raster(s, o);
    EXPECT_EQ(f.at(0, 0).x, 0.0f);
    EXPECT_FLOAT_EQ(f.at(9, 8).x, 1.0f);
    EXPECT_FLOAT_EQ(f.at(10, 8).x, 0.5f);
    EXPECT_EQ(f.at(11, 8).x, 0.0f);
}

TEST(RasterImage, ClipsTrianglesCrossingTheNearPlane) {
    // Camera 1 unit above an endless floor looking at the horizon: the floor's two triangles
    // reach behind the camera. Below the horizon every pixel shows the lit floor (radiance 1
    // under a vertical directional light), above it nothing.
    const int w = 48, h = 32;
    Scene s;
    s.camera.position = {0, 1, 0};
    s.camera.look_at = {0, 1, -1};
    s.camera.fov = radians(60);
    s.lights.push_back(DirectionalLight{{0, -1, 0}, {}});
    add_mesh(s, make_plane(1000), add_material(s, lambert_white()));
    const Film f = render_raster(s, options(w, h));
    for (int py = 0; py < h; ++py)
        for (int px = 0; px < w; ++px) {
            if (py < h / 2 - 1) EXPECT_EQ(f.at(px, py).x, 0.0f) << px << "," << py;
            if (py > h / 2) EXPECT_NEAR(f.at(px, py).x, 1.0f, 1e-6f) << px << "," << py;
        }
}

TEST(RasterImage, TriangleBehindTheCameraIsInvisible) {
    Scene s;
    s.camera.position = {0, 0, 0};
    s.camera.look_at = {0, 0, -1};
    Material m;
    m.emission = {1, 1, 1};
    add_mesh(s, make_box({1, 1, 1}), add_material(s, m), translate({0, 0, 5}));
    add_mesh(s, make_box({0.01f, 0.01f, 0.01f}), 0, translate({0, 0, -50})); // keeps the depth range sane
    const Film f = render_raster(s, options(16, 16));
    for (int py = 0; py < 16; ++py)
        for (int px = 0; px < 16; ++px)
            if (px < 7 || px > 8 || py < 7 || py > 8) EXPECT_EQ(f.at(px, py).x, 0.0f);
}

TEST(RasterImage, DepthTestKeepsTheNearestSurface) {
    const int size = 16;
    Scene s = top_down_scene(4);
    Material red, green;
    red.emission = {1, 0, 0};
    green.emission = {0, 1, 0};
    red.diffuse = red.ambient = green.diffuse = green.ambient = {0, 0, 0};
    const std::uint32_t r = add_material(s, red), g = add_material(s, green);
    add_mesh(s, make_plane(2), r, translate({0, 1, 0})); // nearer to the camera, drawn first
    add_mesh(s, make_plane(4), g);
    const Film f = render_raster(s, options(size, size));
    EXPECT_EQ(f.at(8, 8), (Rgb{1, 0, 0}));
    EXPECT_EQ(f.at(1, 1), (Rgb{0, 1, 0}));
}

TEST(RasterImage, BackFaceCullingOnAClosedBoxChangesNothingVisible) {
    Scene s;
    s.camera.position = {2, 1.5f, 3};
    s.lights.push_back(DirectionalLight{normalize(Vec3{-1, -2, -0.5f}), {}});
    add_mesh(s, make_box({1, 1, 1}), add_material(s, lambert_white()));
    RenderOptions o = options(40, 30);
    RasterStats all, culled;
    const Film a = render_raster(s, o, {}, &all);
    o.cull = CullMode::back;
    const Film b = render_raster(s, o, {}, &culled);
    EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Rgb)), 0);
    EXPECT_LT(culled.raster_triangles, all.raster_triangles);
}

TEST(RasterImage, CullingKeepsTheTrianglesWhoseNormalFacesTheEye) {
    // Random triangles one at a time, some crossing the near plane (clipped), seen by a
    // perspective and an orthographic camera: with back faces culled a triangle is drawn exactly
    // when its geometric normal points towards the eye (setup decides unclipped triangles by the
    // sign of their snapped screen area; this is the world-space definition). Triangles within
    // about 1 degree of edge-on, where rounding may decide either way, are left out.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    int drawn = 0, culled = 0;
    for (int k = 0; k < 400; ++k) {
        Scene s;
        s.camera.position = {0, 0, 4};
        s.camera.near = 0.5f;
        if (k % 2) s.camera.type = Camera::Type::orthographic;
        Mesh m;
        const Vec3 c{u(rng), u(rng), k % 5 == 0 ? 3.6f : u(rng)}; // every fifth one reaches past the near plane
        for (int v = 0; v < 3; ++v) m.positions.push_back(c + Vec3{u(rng), u(rng), u(rng)} * 1.5f);
        m.indices = {0, 1, 2};
        const Vec3 ng = cross(m.positions[1] - m.positions[0], m.positions[2] - m.positions[0]);
        const Vec3 to_eye =
            s.camera.type == Camera::Type::orthographic ? Vec3{0, 0, 1} : s.camera.position - m.positions[0];
        const float cosine = dot(normalize(ng), normalize(to_eye));
        if (std::abs(cosine) < 0.02f) continue;
        m.normals.assign(3, normalize(ng));
        add_mesh(s, m, add_material(s, lambert_white()));
        RenderOptions o = options(64, 48);
        o.cull = CullMode::none;
        RasterStats all, kept;
        render_raster(s, o, {}, &all);
        if (all.raster_triangles == 0) continue; // covers no sample
        o.cull = CullMode::back;
        render_raster(s, o, {}, &kept);
        EXPECT_EQ(kept.raster_triangles > 0, cosine > 0) << "triangle " << k << ", cosine " << cosine;
        (cosine > 0 ? drawn : culled) += 1;
    }
    EXPECT_GT(drawn, 50);
    EXPECT_GT(culled, 50);
}

TEST(RasterImage, TwoSidedLightingFlipsBackFaceNormals) {
    // Looking up at a plane from below, lit from below.
    Scene s;
    s.camera.type = Camera::Type::orthographic;
    s.camera.position = {0, -5, 0};
    s.camera.look_at = {0, 0, 0};
    s.camera.up = {0, 0, 1};
    s.lights.push_back(DirectionalLight{{0, 1, 0}, {}});
    add_mesh(s, make_plane(10), add_material(s, lambert_white()));
    RenderOptions o = options(8, 8);
    o.two_sided = true;
    EXPECT_NEAR(render_raster(s, o).at(4, 4).x, 1.0f, 1e-6f);
    o.two_sided = false;
    EXPECT_EQ(render_raster(s, o).at(4, 4).x, 0.0f);
    o.cull = CullMode::back;
    EXPECT_EQ(render_raster(s, o).at(4, 4).x, 0.0f);
}

TEST(RasterImage, EmissionLeavesTheFrontSideOnly) {
    // An emissive plane (normal +y) and no lights: seen from above it shows its emission, from
    // below it is black, in every shading frequency and with or without two-sided lighting;
    // with two_sided_emission it shows the emission from both sides.
    Material glow;
    glow.diffuse = glow.ambient = {0, 0, 0};
    glow.emission = {0.25f, 0.5f, 1};
    for (bool two_sided_emission : {false, true}) {
        glow.two_sided_emission = two_sided_emission;
        for (float eye_y : {5.0f, -5.0f}) {
            Scene s;
            s.camera.type = Camera::Type::orthographic;
            s.camera.position = {0, eye_y, 0};
            s.camera.look_at = {0, 0, 0};
            s.camera.up = {0, 0, 1};
            add_mesh(s, make_plane(10), add_material(s, glow));
            const bool lit = eye_y > 0 || two_sided_emission;
            for (auto f : {ShadingFrequency::flat, ShadingFrequency::gouraud, ShadingFrequency::phong})
                for (auto eq : {LightingEquation::lecture, LightingEquation::opengl})
                    for (bool two_sided : {true, false}) {
                        RenderOptions o = options(8, 8, f);
                        o.lighting = eq;
                        o.two_sided = two_sided;
                        const Film film = render_raster(s, o);
                        EXPECT_EQ(film.at(4, 4), lit ? glow.emission : (Rgb{0, 0, 0}))
                            << "eye y " << eye_y << ", two-sided emission " << two_sided_emission << ", shading "
                            << static_cast<int>(f) << ", lighting " << static_cast<int>(eq) << ", two-sided "
                            << two_sided;
                        EXPECT_EQ(film.alpha[4 * 8 + 4], 1.0f); // covered either way
                    }
        }
    }
}

namespace {
// A perspective camera at `eye` looking at `look_at`, a directional light and a point light.
Scene two_light_scene(Vec3 eye, Vec3 look_at, Vec3 point_light) {
    Scene s;
    s.camera.position = eye;
    s.camera.look_at = look_at;
    s.lights.push_back(DirectionalLight{normalize(Vec3{-1, -1, -1}), {}});
    PointLight pl;
    pl.position = point_light;
    s.lights.push_back(pl);
    return s;
}
} // namespace

TEST(RasterImage, IdenticalForAnyThreadCount) {
    Scene s = two_light_scene({4, 3, 6}, {0, 1, 0}, {2, 4, 1});
    s.ambient = {0.05f, 0.05f, 0.05f};
    Material m;
    m.specular = {0.6f, 0.6f, 0.6f};
    add_mesh(s, make_teapot(6), add_material(s, m));
    add_mesh(s, make_plane(8), 0);
    for (auto f : {ShadingFrequency::flat, ShadingFrequency::gouraud, ShadingFrequency::phong}) {
        RenderOptions o = options(150, 110, f); // several tiles, a partial last row and column
        o.spp = 4;
        o.threads = 1;
        const Film ref = render_raster(s, o);
        for (int t : {2, 3, 8}) {
            o.threads = t;
            const Film other = render_raster(s, o);
            EXPECT_EQ(std::memcmp(ref.pixels.data(), other.pixels.data(), ref.pixels.size() * sizeof(Rgb)), 0)
                << t << " threads";
        }
    }
}

TEST(RasterImage, VertexColoursOfLargeMeshesOnOneThread) {
    // One object of more than 300,000 vertices: with one thread TBB hands the vertex-colour pass
    // ranges far longer than its grain size, which the pass must take block by block.
    Scene s = two_light_scene({0, 0.5f, 3}, {0, 0, 0}, {1, 2, 2});
    Material m;
    m.specular = {0.5f, 0.5f, 0.5f};
    m.emission = {0.02f, 0.0f, 0.0f}; // the back colours differ from the front ones
    add_mesh(s, make_sphere(1, 800), add_material(s, m));
    ASSERT_GT(s.meshes[0].positions.size(), 300'000u);
    for (auto f : {ShadingFrequency::gouraud, ShadingFrequency::flat})
        for (CullMode cull : {CullMode::back, CullMode::none}) {
            RenderOptions o = options(160, 120, f);
            o.lighting = LightingEquation::opengl; // flat: the provoking vertex's colour
            o.cull = cull;
            o.threads = 2;
            const Film ref = render_raster(s, o);
            o.threads = 1;
            const Film one = render_raster(s, o);
            EXPECT_EQ(std::memcmp(ref.pixels.data(), one.pixels.data(), ref.pixels.size() * sizeof(Rgb)), 0)
                << static_cast<int>(f) << " " << static_cast<int>(cull);
            EXPECT_GT(max_component(one.at(80, 60)), 0.05f); // the lit sphere fills the centre
        }
}

TEST(RasterImage, ProgressReachesOne) {
    Scene s = top_down_scene(2);
    add_mesh(s, make_plane(1), add_material(s, lambert_white()));
    float last = 0;
    render_raster(s, options(300, 200), [&](float f) { last = std::max(last, f); });
    EXPECT_GT(last, 0.5f);
    EXPECT_LE(last, 1.0f);
}

namespace {
// The bounding box of the covered pixels as fractions of the frame's width and height.
std::pair<float, float> coverage_extent(const Film& f) {
    int x0 = f.width, x1 = -1, y0 = f.height, y1 = -1;
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x)
            if (f.alpha[static_cast<std::size_t>(y) * f.width + x] > 0)
                x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    return {float(x1 - x0 + 1) / f.width, float(y1 - y0 + 1) / f.height};
}
} // namespace

TEST(ZeroConfig, ModelFillsAbout80PercentOfTheFrameAndTheKeyLightIsOffTheCameraAxis) {
    const std::filesystem::path teapot = std::filesystem::path(SHADE_ASSETS) / "meshes/teapot/teapot_npm_tri.obj";
    std::vector<std::filesystem::path> models{std::filesystem::path(SHADE_TEST_DATA) / "quad.obj",
                                              std::filesystem::path(SHADE_TEST_DATA) / "models/tri.stl"};
    if (std::filesystem::exists(teapot)) models.push_back(teapot);
    for (const auto& path : models) {
        RenderOptions o;
        o.width = 160;
        o.height = 120;
        const Scene s = load_scene(path, o);
        const Film f = render_raster(s, o);
        const auto [w, h] = coverage_extent(f);
        // The larger extent (relative to its side) is the one the framing fits: 80% within 3%.
        EXPECT_NEAR(std::max(w, h), 0.8f, 0.03f) << path;
        EXPECT_LE(std::min(w, h), 0.83f) << path;
        // Three directional lights; the key (the brightest) at least 30 degrees off the view axis,
        // and one from behind (the rim).
        ASSERT_EQ(s.lights.size(), 3u) << path;
        const Vec3 to_camera = normalize(s.camera.position - s.camera.look_at);
        const auto& key = std::get<DirectionalLight>(s.lights[0]);
        EXPECT_GE(key.color.diffuse.x, std::get<DirectionalLight>(s.lights[1]).color.diffuse.x);
        EXPECT_LT(dot(-key.direction, to_camera), std::cos(radians(30.0f))) << path;
        EXPECT_GT(dot(-key.direction, to_camera), 0.0f) << path; // from the camera's side
        EXPECT_LT(dot(-std::get<DirectionalLight>(s.lights[2]).direction, to_camera), 0.0f) << path;
    }
    // --ground: a plane below the model, under its centre, that the Whitted tracer shadows.
    RenderOptions o;
    o.width = 80;
    o.height = 60;
    o.ground = true;
    const Scene g = load_scene(std::filesystem::path(SHADE_TEST_DATA) / "models/tri.stl", o);
    ASSERT_EQ(g.objects.back().name, "ground");
    EXPECT_LE(transform_point(g.objects.back().world_from_object, {0, 0, 0}).y, g.objects[0].world_from_object.m[1][3]);
}
