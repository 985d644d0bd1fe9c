// Textures: sampling (bilinear at texel centres, wrap modes, mip pyramid and level selection),
// sRGB decoding of colour images, texture mapping in both renderers against the texels,
// alpha masks, normal maps; and the loaders that bring textures in.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "shade/io.h"
#include "shade/raster.h"
#include "shade/trace.h"

using namespace shade;
namespace fs = std::filesystem;

namespace {
// A w x h texture whose texel (x, y) is (x / w, y / h, 0.5, alpha(x, y)).
std::shared_ptr<Texture> ramp(int w, int h, Wrap wrap = Wrap::repeat, float alpha_hole_x = -1) {
    std::vector<Vec4f> t;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) t.push_back({float(x) / w, float(y) / h, 0.5f, x == alpha_hole_x ? 0.0f : 1.0f});
    return make_texture(w, h, std::move(t), wrap, wrap);
}
// An orthographic camera looking down -z at the unit square [0,1]^2 (uv (0,0) at its top-left).
Scene square_scene(Material m) {
    Scene s;
    s.camera.type = Camera::Type::orthographic;
    s.camera.position = {0.5f, 0.5f, 5};
    s.camera.look_at = {0.5f, 0.5f, 0};
    s.camera.height = 1;
    s.materials.push_back(m);
    Mesh q;
    q.positions = {{0, 1, 0}, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    q.normals.assign(4, Vec3{0, 0, 1});
    q.uvs = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
    q.indices = {0, 1, 2, 0, 2, 3};
    s.meshes.push_back(q);
    s.objects.push_back({"square", 0, 0, {}, 0});
    return s;
}
} // namespace

TEST(Texture, BilinearAtTexelCentresAndWrapModes) {
    const auto t = ramp(4, 2);
    // The centre of texel (x, y) is uv ((x + 0.5) / 4, (y + 0.5) / 2).
    const Vec4f c = sample_texture(*t, {2.5f / 4, 1.5f / 2}, 0);
    EXPECT_FLOAT_EQ(c.r, 0.5f);
    EXPECT_FLOAT_EQ(c.g, 0.5f);
    // Half-way between texels 0 and 1: their mean.
    EXPECT_FLOAT_EQ(sample_texture(*t, {1.0f / 4, 0.5f / 2}, 0).r, 0.125f);
    // Repeat: uv + 1 is the same; clamp: beyond the edge is the edge; mirror: reflected.
    EXPECT_FLOAT_EQ(sample_texture(*t, {1 + 2.5f / 4, 0.25f}, 0).r, 0.5f);
    const auto clamped = ramp(4, 2, Wrap::clamp);
    EXPECT_FLOAT_EQ(sample_texture(*clamped, {1.7f, 0.25f}, 0).r, 0.75f);
    const auto mirrored = ramp(4, 2, Wrap::mirror);
    EXPECT_FLOAT_EQ(sample_texture(*mirrored, {1 + 0.5f / 4, 0.25f}, 0).r, 0.75f); // texel 4 mirrors to 3
}

TEST(Texture, MipPyramidAveragesAndLevelSelection) {
    const auto t = ramp(8, 8);
    ASSERT_EQ(t->levels.size(), 4u); // 8, 4, 2, 1
    EXPECT_EQ(t->levels[3].width, 1);
    EXPECT_NEAR(t->levels[3].texels[0].r, (0 + 1 + 2 + 3 + 4 + 5 + 6 + 7) / 8.0f / 8, 1e-6f); // the mean
    EXPECT_FLOAT_EQ(sample_texture(*t, {0.3f, 0.7f}, 3).r, t->levels[3].texels[0].r);
    EXPECT_FLOAT_EQ(mip_level(1), 0.0f);
    EXPECT_FLOAT_EQ(mip_level(16), 2.0f); // a sample covering 4 x 4 texels reads level 2
    EXPECT_FLOAT_EQ(mip_level(0.01f), 0.0f);
}

TEST(Texture, ColourImagesAreDecodedFromSrgb) {
    const fs::path d = fs::temp_directory_path() / ("shade_tex_" + std::to_string(::getpid()));
    fs::create_directories(d);
    Film f(2, 1);
    f.pixels = {{srgb_decode(0.5f), 0, 0}, {1, 1, 1}};
    write_image(f, d / "t.png", {0, ToneMap::clamp, INFINITY, false}); // stores 128 for the first red
    const auto colour = load_texture(d / "t.png", true, Wrap::repeat, Wrap::repeat, nullptr);
    const auto data = load_texture(d / "t.png", false, Wrap::repeat, Wrap::repeat, nullptr);
    EXPECT_NEAR(colour->levels[0].texels[0].r, srgb_decode(128 / 255.0f), 1e-6f);
    EXPECT_NEAR(data->levels[0].texels[0].r, 128 / 255.0f, 1e-6f);
    Warnings w;
    const auto missing = load_texture(d / "nope.png", true, Wrap::repeat, Wrap::repeat, &w);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].message.find("checkerboard"), std::string::npos);
    EXPECT_EQ(missing->width(), 8); // the visible fallback
    fs::remove_all(d);
}

TEST(TextureMapping, BothRenderersShowTheTexelsAtPixelCentres) {
    // 4 x 4 pixels over a 4 x 4 texture: each pixel centre is a texel centre, at mip level 0.
    Material m;
    m.model = ReflectionModel::lambert;
    m.diffuse = m.ambient = {0, 0, 0};
    m.emission = {1, 1, 1};
    m.emission_map.texture = ramp(4, 4);
    const Scene s = square_scene(m);
    RenderOptions o;
    o.width = o.height = 4;
    const Film r = render_raster(s, o);
    o.renderer = Renderer::trace;
    const Film t = render_trace(s, o);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            EXPECT_NEAR(r.at(x, y).x, x / 4.0f, 1e-5f) << x << "," << y;
            EXPECT_NEAR(r.at(x, y).y, y / 4.0f, 1e-5f) << x << "," << y;
            EXPECT_NEAR(t.at(x, y).x, x / 4.0f, 1e-5f) << x << "," << y;
            EXPECT_NEAR(t.at(x, y).y, y / 4.0f, 1e-5f) << x << "," << y;
        }
}

TEST(TextureMapping, AlphaMaskCutsHolesInBothRenderers) {
    Material m;
    m.emission = {1, 1, 1};
    m.diffuse = m.ambient = {0, 0, 0};
    m.color_map.texture = ramp(4, 4, Wrap::repeat, 1); // texel column 1 fully transparent
    m.alpha_mask = true;
    Scene s = square_scene(m);
    RenderOptions o;
    o.width = o.height = 4;
    const Film r = render_raster(s, o);
    o.renderer = Renderer::trace;
    const Film t = render_trace(s, o);
    for (int y = 0; y < 4; ++y) {
        EXPECT_EQ(r.alpha[y * 4 + 1], 0.0f);
        EXPECT_EQ(t.alpha[y * 4 + 1], 0.0f);
        EXPECT_EQ(r.alpha[y * 4 + 2], 1.0f);
        EXPECT_EQ(t.alpha[y * 4 + 2], 1.0f);
    }
}

TEST(TextureMapping, NormalMapTiltsTheShadingNormal) {
    // A constant normal map (0.6, 0, 0.8) in tangent space on the square (tangent +x): under a
    // light along -z the Lambert term is n'.l = 0.8; under a light from +x it is 0.6.
    Material m;
    m.model = ReflectionModel::lambert;
    m.diffuse = {1, 1, 1};
    m.ambient = {0, 0, 0};
    m.normal_map.texture = make_texture(1, 1, {Vec4f{0.8f, 0.5f, 0.9f, 1}});
    Scene s = square_scene(m);
    s.lights.push_back(DirectionalLight{{0, 0, -1}, {}});
    RenderOptions o;
    o.width = o.height = 4;
    EXPECT_NEAR(render_raster(s, o).at(1, 1).x, 0.8f, 1e-4f);
    s.lights[0] = DirectionalLight{{-1, 0, 0}, {}};
    EXPECT_NEAR(render_raster(s, o).at(1, 1).x, 0.6f, 1e-4f);
    o.renderer = Renderer::trace;
    EXPECT_NEAR(render_trace(s, o).at(1, 1).x, 0.6f, 1e-4f);
}

TEST(TextureLoaders, ObjMtlMapsAndGltfImages) {
    // An OBJ with vt and map_Kd: the texture decoded as colour, v flipped to shade's convention.
    const fs::path d = fs::temp_directory_path() / ("shade_objtex_" + std::to_string(::getpid()));
    fs::create_directories(d);
    Film f(2, 2);
    f.pixels = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    write_image(f, d / "tex.png", {0, ToneMap::clamp, INFINITY, false});
    std::ofstream(d / "m.mtl") << "newmtl t\nKd 1 1 1\nmap_Kd -o 0 0 -s 1 1 tex.png\nmap_bump h.png\n";
    std::ofstream(d / "m.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl t\nf 1/1 2/2 3/3\n";
    Warnings w;
    const Model m = load_model(d / "m.obj", kDefaultCreaseAngle, &w);
    ASSERT_TRUE(m.materials[0].color_map);
    EXPECT_EQ(m.materials[0].color_map.texture->width(), 2);
    ASSERT_EQ(m.meshes[0].uvs.size(), 3u);
    bool missing_warned = false; // map_bump h.png does not exist: a warning and a checkerboard
    for (const auto& x : w) missing_warned |= x.message.find("'h.png' not found") != std::string::npos;
    EXPECT_TRUE(missing_warned);
    EXPECT_TRUE(m.materials[0].normal_map); // a height map becomes a normal map
    // vt (0, 0) is the bottom-left of the image: shade's uv (0, 1).
    for (std::size_t i = 0; i < 3; ++i)
        if (m.meshes[0].positions[i] == Vec3{0, 0, 0}) EXPECT_EQ(m.meshes[0].uvs[i], (Vec2{0, 1}));
    fs::remove_all(d);
    const fs::path assets = fs::path(SHADE_ASSETS) / "gltf" / "BoxTextured-glTF-Binary" / "BoxTextured.glb";
    if (!fs::exists(assets)) GTEST_SKIP() << "shared assets not found (optional)";
    const Model box = load_model(assets);
    ASSERT_TRUE(box.materials[0].color_map);
    EXPECT_GT(box.materials[0].color_map.texture->width(), 100);
    EXPECT_EQ(box.meshes[0].uvs.size(), box.meshes[0].positions.size());
}

TEST(Texture, HeightMapsBecomeNormalMaps) {
    // Heights rising along +u tilt the normal towards -u; rising towards the top (-v), towards -v's "up".
    std::vector<Vec4f> h;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) h.push_back({x * 0.25f, 0, 0, 1});
    const auto n = normal_map_from_heights(*make_texture(4, 4, h), 1);
    const Vec4f c = n->levels[0].texels[1 * 4 + 1];
    EXPECT_LT(c.r, 0.5f);               // x component negative
    EXPECT_NEAR(c.g, 0.5f, 1e-6f);      // no slope along v
    EXPECT_GT(c.b, 0.5f);               // still facing out
    std::vector<Vec4f> flat(16, Vec4f{0.3f, 0, 0, 1});
    const Vec4f f = normal_map_from_heights(*make_texture(4, 4, flat), 1)->levels[0].texels[5];
    EXPECT_FLOAT_EQ(f.b, 1.0f);         // a flat height map is the unperturbed normal
}
