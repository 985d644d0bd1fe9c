// The scene format: fields, defaults, transforms, and diagnostics (position, "did you mean",
// all errors of a file collected).
#include <gtest/gtest.h>

#include "shade/io.h"

using namespace shade;

namespace {
Scene parse(std::string_view text, RenderOptions& o) { return parse_scene(text, "s.json", SHADE_TEST_DATA, o); }
Scene parse(std::string_view text) {
    RenderOptions o;
    return parse(text, o);
}
std::vector<Diagnostic> errors(std::string_view text) {
    try {
        parse(text);
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "no error for: " << text;
    return {};
}
bool has(const std::vector<Diagnostic>& ds, std::string_view what, int line = -1, int col = -1) {
    for (const auto& d : ds)
        if (d.message.find(what) != std::string::npos && (line < 0 || d.line == line) && (col < 0 || d.column == col))
            return true;
    for (const auto& d : ds) ADD_FAILURE() << "have: " << d.to_string();
    return false;
}
} // namespace

TEST(SceneFormat, EmptySceneHasDocumentedDefaults) {
    RenderOptions o;
    const Scene s = parse("{}", o);
    EXPECT_EQ(s.ambient, (Rgb{0, 0, 0}));
    EXPECT_TRUE(s.lights.empty());
    EXPECT_EQ(o.width, 800);
    EXPECT_EQ(o.height, 600);
    EXPECT_EQ(o.shading, ShadingFrequency::phong);
    EXPECT_EQ(o.lighting, LightingEquation::lecture);
    EXPECT_EQ(s.camera.type, Camera::Type::perspective);
    EXPECT_NEAR(s.camera.fov, radians(45), 1e-6f);
}

TEST(SceneFormat, FullScene) {
    RenderOptions o;
    const Scene s = parse(R"({
      "camera": {"type": "orthographic", "height": 4, "position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1]},
      "image": {"width": 64, "height": 32},
      "ambient": 0.1,
      "lights": [
        {"type": "directional", "direction": [0, -2, 0], "color": [1, 0.5, 0.25], "intensity": 2},
        {"type": "point", "position": [1, 2, 3], "attenuation": [1, 0.1, 0.01], "diffuse": [0.5, 0.5, 0.5], "ambient": 0.2},
        {"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0], "cutoff": 25, "exponent": 12}
      ],
      "materials": {"red": {"model": "phong", "diffuse": [0.8, 0.1, 0.1], "specular": 0.5, "shininess": 40, "emission": [0, 0, 0.1]}},
      "objects": [
        {"shape": "sphere", "radius": 0.5, "segments": 8, "material": "red", "transform": {"translate": [1, 0, 0]}},
        {"shape": "box", "size": [1, 2, 3]},
        {"shape": "plane", "size": 4},
        {"shape": "teapot", "subdivisions": 2}
      ],
      "render": {"shading": "gouraud", "lighting": "opengl", "spp": 4, "cull": "back", "two_sided": false,
                 "exposure": -1, "tonemap": "reinhard", "threads": 3}
    })",
                          o);
    EXPECT_EQ(o.width, 64);
    EXPECT_EQ(o.shading, ShadingFrequency::gouraud);
    EXPECT_EQ(o.lighting, LightingEquation::opengl);
    EXPECT_EQ(o.spp, 4);
    EXPECT_EQ(o.cull, CullMode::back);
    EXPECT_FALSE(o.two_sided);
    EXPECT_EQ(o.sensor.exposure, -1);
    EXPECT_EQ(o.sensor.tonemap, ToneMap::reinhard);
    EXPECT_EQ(o.threads, 3);
    EXPECT_EQ(s.camera.type, Camera::Type::orthographic);
    EXPECT_EQ(s.camera.height, 4);
    EXPECT_EQ(s.ambient, (Rgb{0.1f, 0.1f, 0.1f}));
    ASSERT_EQ(s.lights.size(), 3u);
    const auto& d = std::get<DirectionalLight>(s.lights[0]);
    EXPECT_EQ(d.direction, (Vec3{0, -1, 0}));      // normalised
    EXPECT_EQ(d.color.diffuse, (Rgb{2, 1, 0.5f})); // colour x intensity
    EXPECT_EQ(d.color.specular, (Rgb{2, 1, 0.5f}));
    EXPECT_EQ(d.color.ambient, (Rgb{0, 0, 0}));
    const auto& p = std::get<PointLight>(s.lights[1]);
    EXPECT_EQ(p.attenuation.linear, 0.1f);
    EXPECT_EQ(p.color.diffuse, (Rgb{0.5f, 0.5f, 0.5f}));
    EXPECT_EQ(p.color.specular, (Rgb{1, 1, 1}));
    EXPECT_EQ(p.color.ambient, (Rgb{0.2f, 0.2f, 0.2f}));
    const auto& sp = std::get<SpotLight>(s.lights[2]);
    EXPECT_NEAR(sp.cutoff, radians(25), 1e-6f);
    EXPECT_EQ(sp.exponent, 12);
    EXPECT_EQ(sp.attenuation.quadratic, 1.0f); // default inverse square
    ASSERT_EQ(s.objects.size(), 4u);
    const Material& red = s.materials[s.objects[0].material];
    EXPECT_EQ(red.name, "red");
    EXPECT_EQ(red.model, ReflectionModel::phong);
    EXPECT_EQ(red.ambient, red.diffuse); // ka defaults to kd
    EXPECT_EQ(red.specular, (Rgb{0.5f, 0.5f, 0.5f}));
    EXPECT_EQ(s.materials[s.objects[1].material].name, "default");
    EXPECT_EQ(s.objects[0].world_from_object.m[0][3], 1.0f);
}

TEST(SceneFormat, TransformOrderIsScaleRotateTranslate) {
    const Scene s = parse(R"({"objects": [{"shape": "box", "transform":
        {"translate": [10, 0, 0], "rotate": [90, 0, 0, 1], "scale": [2, 1, 1]}}]})");
    const Vec3 p = transform_point(s.objects[0].world_from_object, {1, 0, 0});
    EXPECT_NEAR(p.x, 10, 1e-5f); // scaled to (2,0,0), rotated to (0,2,0), moved to (10,2,0)
    EXPECT_NEAR(p.y, 2, 1e-5f);
    const Scene m = parse(R"({"objects": [{"shape": "box", "transform":
        {"matrix": [1,0,0,5, 0,1,0,6, 0,0,1,7, 0,0,0,1]}}]})");
    EXPECT_EQ(transform_point(m.objects[0].world_from_object, {0, 0, 0}), (Vec3{5, 6, 7}));
}

TEST(SceneFormat, MeshFileRelativeToScene) {
    const Scene s = parse(R"({"objects": [{"mesh": "quad.obj"}, {"mesh": "quad.obj"}]})");
    ASSERT_EQ(s.objects.size(), 2u);
    EXPECT_EQ(s.meshes.size(), 1u); // loaded once
    EXPECT_EQ(s.triangle_count(), 4u);
}

TEST(SceneDiagnostics, UnknownFieldWithSuggestion) {
    const auto e = errors("{\n  \"lihgts\": []\n}");
    EXPECT_TRUE(has(e, "unknown field 'lihgts' (did you mean 'lights'?)", 2, 3));
}

TEST(SceneDiagnostics, UnknownFieldListsChoicesWhenNothingIsClose) {
    EXPECT_TRUE(has(errors(R"({"camera": {"zzzzzzzz": 1}})"), "expected one of: type, position"));
}

TEST(SceneDiagnostics, UnknownLightTypeAndEnumValues) {
    EXPECT_TRUE(
        has(errors(R"({"lights": [{"type": "spt"}]})"), "unknown light type 'spt' (did you mean 'spot'?)", 1, 22));
    EXPECT_TRUE(has(errors(R"({"render": {"shading": "gourad"}})"), "did you mean 'gouraud'"));
    EXPECT_TRUE(has(errors(R"({"materials": {"m": {"model": "blinn"}}})"), "unknown value 'blinn'"));
    EXPECT_TRUE(has(errors(R"({"lights": [{"type": "point", "cutoff": 3}]})"), "unknown field 'cutoff'"));
}

TEST(SceneDiagnostics, TypesRangesAndGeometry) {
    EXPECT_TRUE(has(errors(R"({"image": {"width": 0}})"), "image.width: 0 is out of range"));
    EXPECT_TRUE(has(errors(R"({"image": {"width": 10.5}})"), "whole number"));
    EXPECT_TRUE(has(errors(R"({"ambient": [1, 2]})"), "expected an array of 3 numbers, found 2 items"));
    EXPECT_TRUE(has(errors(R"({"ambient": [1, -2, 0]})"), "ambient[1]"));
    EXPECT_TRUE(has(errors(R"({"lights": [{"type": "spot", "cutoff": 120}]})"), "cutoff"));
    EXPECT_TRUE(
        has(errors(R"({"lights": [{"type": "point", "attenuation": [0, 0, 0]}]})"), "kc + kl + kq must be > 0"));
    EXPECT_TRUE(has(errors(R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})"), "zero vector"));
    EXPECT_TRUE(has(errors(R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 0]}})"), "look_at must differ"));
    EXPECT_TRUE(has(errors(R"({"camera": {"position": [0, 5, 0], "look_at": [0, 0, 0]}})"), "up must not be parallel"));
    EXPECT_TRUE(has(errors(R"({"camera": {"fov": 180}})"), "camera.fov"));
    EXPECT_TRUE(has(errors(R"({"camera": {"height": 3}})"), "only an orthographic camera has a height"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"shape": "box", "transform": {"scale": 0}}]})"), "singular"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"shape": "box", "radius": 1}]})"), "not a parameter of shape 'box'"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"radius": 1}]})"), "needs exactly one of 'shape'"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"shape": "box", "material": "rde"}], "materials": {"red": {}}})"),
                    "no material named 'rde' (did you mean 'red'?)"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"mesh": "missing.obj"}]})"), "cannot open file"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"mesh": "bad_index.obj"}]})"), "cannot load 'bad_index.obj'"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"mesh": "x.stl"}]})"), "not a supported mesh format"));
}

TEST(SceneDiagnostics, AllErrorsOfAFileAreCollected) {
    const auto e =
        errors(R"({"image": {"width": -1, "height": 0}, "ambient": "white", "lights": [{"type": "laser"}]})");
    EXPECT_EQ(e.size(), 4u);
    for (const auto& d : e) {
        EXPECT_EQ(d.file, "s.json");
        EXPECT_EQ(d.line, 1);
        EXPECT_GT(d.column, 0);
    }
}

TEST(SceneDiagnostics, LoadSceneErrors) {
    RenderOptions o;
    EXPECT_THROW(load_scene(std::string(SHADE_TEST_DATA) + "/nope.json", o), InputError);
    EXPECT_THROW(load_scene(std::string(SHADE_TEST_DATA) + "/quad.png", o), InputError);
    try {
        load_scene(SHADE_TEST_DATA, o);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(e.diagnostics()[0].message.find("unknown scene format"), std::string::npos);
    }
}

TEST(SceneDiagnostics, ModelFileGetsCameraLightsAndMaterial) {
    RenderOptions o;
    const Scene s = load_scene(std::string(SHADE_TEST_DATA) + "/quad.obj", o);
    EXPECT_EQ(s.objects.size(), 1u);
    EXPECT_FALSE(s.lights.empty());
    EXPECT_TRUE(s.validate().empty());
}
