// The scene format: fields, defaults, transforms, and diagnostics (position, "did you mean",
// all errors of a file collected); the path tracer's settings and a model's own emitters.
#include <gtest/gtest.h>

#include <fstream>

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
        {"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0], "cutoff": 25, "exponent": 12, "inner_cutoff": 10}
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
    ASSERT_TRUE(sp.inner_cutoff);
    EXPECT_NEAR(*sp.inner_cutoff, radians(10), 1e-6f);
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
    EXPECT_TRUE(has(errors(R"({"lights": [{"type": "spot", "cutoff": 20, "inner_cutoff": 30}]})"),
                    "inner_cutoff: 30 is larger than the cutoff (20)"));
    EXPECT_TRUE(has(errors(R"({"environment": {"color": 1, "illuminate": 1}})"), "environment.illuminate"));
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
    EXPECT_TRUE(has(errors(R"({"objects": [{"mesh": "x.fbx"}]})"), "not a supported model format"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"mesh": "x.stl"}]})"), "cannot open file"));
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

TEST(SceneOptics, MaterialsEnvironmentAndLightRadius) {
    RenderOptions o;
    const Scene s = parse(R"({
      "environment": {"color": [0.2, 0.4, 0.8], "intensity": 2, "rotation": 90, "ambient_from_environment": true},
      "lights": [{"type": "point", "position": [0, 3, 0], "radius": 0.25}, {"type": "spot", "radius": 1}],
      "materials": {
        "glass": {"reflection": 1, "transmission": [1, 0.9, 0.8], "ior": 1.5, "fresnel": "dielectric", "absorption": 0.1},
        "gold": {"metal": "gold"},
        "cr": {"metal": "Cr", "fresnel": "conductor-approx", "diffuse": 0.1},
        "plastic": {"fresnel": "schlick", "f0": 0.04, "fresnel_specular": true, "specular": 1},
        "metal": {"fresnel": "conductor", "eta": [0.2, 0.4, 1.4], "k": [3, 2.5, 1.9], "reflection": 1}
      },
      "objects": [{"shape": "sphere", "radius": 0.5, "material": "glass"},
                  {"shape": "plane", "checker": {"squares": 4, "material": "gold"}}],
      "render": {"renderer": "trace", "max_depth": 9, "light_samples": 25, "seed": 3}
    })",
                          o);
    EXPECT_EQ(o.renderer, Renderer::trace);
    EXPECT_EQ(o.max_depth, 9);
    EXPECT_EQ(o.light_samples, 25);
    EXPECT_EQ(o.seed, 3u);
    EXPECT_EQ(s.environment.color, (Rgb{0.2f, 0.4f, 0.8f}));
    EXPECT_NEAR(s.environment.rotation, radians(90), 1e-6f);
    EXPECT_NEAR(s.ambient.z, 1.6f, 1e-6f); // derived from the environment only when asked
    EXPECT_EQ(std::get<PointLight>(s.lights[0]).radius, 0.25f);
    EXPECT_EQ(std::get<SpotLight>(s.lights[1]).radius, 1.0f);
    const Material& glass = s.materials[0];
    EXPECT_EQ(glass.fresnel, FresnelMode::dielectric);
    EXPECT_EQ(glass.transmission, (Rgb{1, 0.9f, 0.8f}));
    EXPECT_EQ(glass.absorption, (Rgb{0.1f, 0.1f, 0.1f}));
    const Material& gold = s.materials[1];
    EXPECT_EQ(gold.fresnel, FresnelMode::conductor);
    EXPECT_EQ(gold.eta, find_metal("gold")->eta);
    EXPECT_EQ(gold.reflection, (Rgb{1, 1, 1}));
    EXPECT_EQ(gold.diffuse, (Rgb{0, 0, 0}));
    EXPECT_EQ(s.materials[2].fresnel, FresnelMode::conductor_approx);
    EXPECT_EQ(s.materials[2].diffuse, (Rgb{0.1f, 0.1f, 0.1f}));
    EXPECT_TRUE(s.materials[3].fresnel_specular);
    EXPECT_EQ(*s.materials[3].f0, (Rgb{0.04f, 0.04f, 0.04f}));
    EXPECT_EQ(s.materials[4].k, (Rgb{3, 2.5f, 1.9f}));
    EXPECT_EQ(s.objects[0].sphere_radius, 0.5f); // exact sphere for the tracer
    ASSERT_EQ(s.objects.size(), 3u);             // the checker adds the odd squares as an object
    EXPECT_EQ(s.meshes[s.objects[1].mesh].triangle_count() + s.meshes[s.objects[2].mesh].triangle_count(), 32u);
    EXPECT_EQ(s.materials[s.objects[2].material].name, "gold");
}

TEST(SceneOptics, Diagnostics) {
    EXPECT_TRUE(
        has(errors(R"({"materials": {"m": {"metal": "gould"}}})"), "unknown metal 'gould' (did you mean 'gold'?)"));
    EXPECT_TRUE(
        has(errors(R"({"materials": {"m": {"metal": "gold", "transmission": 1}}})"), "a conductor transmits nothing"));
    EXPECT_TRUE(has(errors(R"({"materials": {"m": {"reflection": 1.5}}})"), "would create energy"));
    EXPECT_TRUE(has(errors(R"({"materials": {"m": {"fresnel": "fresnel"}}})"), "unknown value 'fresnel'"));
    EXPECT_TRUE(has(errors(R"({"materials": {"m": {"f0": 0.04}}})"), "only used with"));
    EXPECT_TRUE(has(errors(R"({"materials": {"m": {"ior": 0}}})"), "ior"));
    EXPECT_TRUE(has(errors(R"({"environment": {"file": "nope.hdr"}})"), "cannot open file"));
    EXPECT_TRUE(has(errors(R"({"environment": {"file": "quad.obj"}})"), "unknown environment image format"));
    EXPECT_TRUE(has(errors(R"({"environment": {"colour": 1}})"), "did you mean 'color'"));
    EXPECT_TRUE(has(errors(R"({"lights": [{"type": "directional", "radius": 1}]})"), "unknown field 'radius'"));
    EXPECT_TRUE(has(errors(R"({"render": {"renderer": "photon"}})"), "unknown value 'photon'"));
    EXPECT_TRUE(has(errors(R"({"render": {"max_depth": 2000}})"), "max_depth"));
    EXPECT_TRUE(has(errors(R"({"objects": [{"shape": "box", "checker": {}}]})"), "not a parameter of shape 'box'"));
    EXPECT_TRUE(
        has(errors(R"({"objects": [{"shape": "plane", "checker": {"material": "x"}}]})"), "no material named 'x'"));
}

TEST(SceneOptics, BlenderEnvironmentImages) {
    const std::filesystem::path dir = std::filesystem::path(SHADE_ASSETS) / "hdri" / "blender";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared assets not found at " << dir << " (optional)";
    // The DWAB-compressed EXR and its Radiance HDR copy (made by oiiotool) hold the same sky.
    const EnvironmentImage exr = load_environment_image(dir / "studio.exr");
    const EnvironmentImage hdr = load_environment_image(dir / "studio.hdr");
    ASSERT_EQ(exr.width, 1024);
    ASSERT_EQ(exr.height, 512);
    ASSERT_EQ(hdr.width, exr.width);
    float peak = 0;
    double diff = 0, sum = 0;
    for (std::size_t i = 0; i < exr.texels.size(); ++i) {
        peak = std::max(peak, max_component(exr.texels[i]));
        diff += std::abs(exr.texels[i].y - hdr.texels[i].y);
        sum += exr.texels[i].y;
    }
    EXPECT_GT(peak, 100.0f); // the assets README: "studio.exr peaks at about 111"
    EXPECT_LT(peak, 125.0f);
    EXPECT_LT(diff / sum, 0.02); // RGBE keeps 8 bits of mantissa: about 1% apart
}

// ---- the path tracer's settings, the thin lens, emission -------------------------------------

TEST(ScenePath, RenderCameraAndMaterialFields) {
    RenderOptions o;
    const Scene s = parse(R"({
      "camera": {"position": [0, 0, 5], "aperture": 0.1, "focus_distance": 4},
      "materials": {"lamp": {"emission": 2, "two_sided_emission": true, "normalized": true}, "plain": {}},
      "render": {"renderer": "path", "spp": 1048576, "path_sampling": "bsdf", "russian_roulette": false,
                 "time": 2.5, "max_depth": 1024}
    })",
                          o);
    EXPECT_EQ(s.camera.aperture, 0.1f);
    EXPECT_EQ(s.camera.focus_distance, 4.0f);
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_TRUE(s.materials[0].two_sided_emission);
    EXPECT_TRUE(s.materials[0].normalized);
    EXPECT_FALSE(s.materials[1].two_sided_emission); // documented defaults
    EXPECT_FALSE(s.materials[1].normalized);
    EXPECT_EQ(o.renderer, Renderer::path);
    EXPECT_EQ(o.spp, 1048576);
    EXPECT_EQ(o.path_sampling, PathSampling::bsdf);
    EXPECT_FALSE(o.russian_roulette);
    EXPECT_EQ(o.time_limit, 2.5);
    EXPECT_EQ(o.max_depth, 1024);
    RenderOptions d;
    const Scene e = parse("{}", d);
    EXPECT_EQ(e.camera.aperture, 0.0f); // a pinhole
    EXPECT_EQ(e.camera.focus_distance, 0.0f);
    EXPECT_EQ(d.path_sampling, PathSampling::mis);
    EXPECT_TRUE(d.russian_roulette);
    EXPECT_EQ(d.time_limit, 0.0);
}

TEST(ScenePath, DefaultDepthIsSixteenForThePathTracerOnly) {
    const auto depth = [](std::string_view text, RenderOptions o = {}) {
        parse(text, o);
        return o.max_depth;
    };
    EXPECT_EQ(depth(R"({"render": {"renderer": "path"}})"), 16);
    EXPECT_EQ(depth(R"({"render": {"renderer": "path", "max_depth": 5}})"), 5); // the file's own choice
    EXPECT_EQ(depth(R"({"render": {"renderer": "trace"}})"), 5);
    EXPECT_EQ(depth("{}"), 5);
    RenderOptions path;
    path.renderer = Renderer::path;
    EXPECT_EQ(depth("{}", path), 16); // the caller's renderer
    EXPECT_EQ(depth(R"({"render": {"renderer": "raster"}})", path), 5);
    path.max_depth = 7;
    EXPECT_EQ(depth("{}", path), 7); // the caller's own depth
    RenderOptions model;
    model.renderer = Renderer::path;
    load_scene(std::string(SHADE_TEST_DATA) + "/quad.obj", model);
    EXPECT_EQ(model.max_depth, 16);
}

TEST(ScenePath, Diagnostics) {
    EXPECT_TRUE(has(errors(R"({"render": {"spp": 1048577}})"), "render.spp: 1.04858e+06 is out of range"));
    EXPECT_TRUE(has(errors(R"({"render": {"max_depth": 1025}})"), "render.max_depth: 1025 is out of range"));
    EXPECT_TRUE(has(errors(R"({"render": {"path_sampling": "light-only"}})"),
                    "render.path_sampling: unknown value 'light-only'"));
    EXPECT_TRUE(has(errors(R"({"render": {"path_sampling": "mus"}})"), "did you mean 'mis'"));
    EXPECT_TRUE(has(errors(R"({"render": {"russian_roulete": true}})"), "did you mean 'russian_roulette'"));
    EXPECT_TRUE(has(errors(R"({"render": {"russian_roulette": 1}})"), "expected true or false"));
    EXPECT_TRUE(has(errors(R"({"render": {"time": -1}})"), "render.time: -1 is out of range"));
    EXPECT_TRUE(has(errors(R"({"render": {"time": "1s"}})"), "render.time: expected a number"));
    EXPECT_TRUE(has(errors(R"({"camera": {"aperture": -0.1}})"), "camera.aperture: -0.1 is out of range"));
    EXPECT_TRUE(has(errors(R"({"camera": {"focus_distance": -1}})"), "camera.focus_distance"));
    EXPECT_TRUE(has(errors(R"({"camera": {"apperture": 0.1}})"), "did you mean 'aperture'"));
    EXPECT_TRUE(has(errors(R"({"camera": {"type": "orthographic", "aperture": 0.1}})"),
                    "camera.aperture: only a perspective camera has a lens", 1, 49));
    EXPECT_TRUE(has(errors(R"({"camera": {"type": "orthographic", "focus_distance": 2}})"), "camera.focus_distance"));
    EXPECT_TRUE(has(errors(R"({"materials": {"m": {"two_sided_emission": "yes"}}})"), "expected true or false"));
    EXPECT_TRUE(has(errors(R"({"materials": {"m": {"normalised": true}}})"), "did you mean 'normalized'"));
}

namespace {
// A one-quad glTF (a triangle strip over the unit square in z = 0) per material given.
std::filesystem::path write_gltf(const std::string& name, const std::string& materials, int count) {
    std::string prims;
    for (int i = 0; i < count; ++i)
        prims += std::string(i ? "," : "") +
                 R"({"attributes": {"POSITION": 0}, "indices": 1, "mode": 5, "material": )" + std::to_string(i) + "}";
    const std::filesystem::path p = std::filesystem::path(testing::TempDir()) / name;
    std::ofstream(p) << R"({"asset": {"version": "2.0"},
      "buffers": [{"byteLength": 56, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAACAPwAAgD8AAAAAAAABAAIAAwA="}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 8}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                    {"bufferView": 1, "componentType": 5123, "count": 4, "type": "SCALAR"}],
      "materials": [)" + materials +
                            R"(],
      "meshes": [{"primitives": [)" +
                            prims + R"(]}],
      "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
    return p;
}
} // namespace

TEST(ScenePath, GltfDoubleSidedEmittersEmitFromBothSides) {
    const Model m = load_model(write_gltf("emitters.gltf",
                                          R"({"name": "lamp", "emissiveFactor": [1, 1, 1], "doubleSided": true},
                                             {"name": "front", "emissiveFactor": [1, 0, 0]},
                                             {"name": "plain", "doubleSided": true})",
                                          3));
    ASSERT_GE(m.materials.size(), 3u); // and the loader's default material for primitives without one
    EXPECT_TRUE(m.materials[0].two_sided_emission);
    EXPECT_FALSE(m.materials[1].two_sided_emission); // single-sided: the front only
    EXPECT_FALSE(m.materials[2].two_sided_emission); // double-sided but emits nothing
}

TEST(ScenePath, EmissiveModelGetsNoLightRig) {
    RenderOptions o;
    const Scene lit = load_scene(write_gltf("lamp.gltf", R"({"name": "lamp", "emissiveFactor": [1, 1, 1]})", 1), o);
    EXPECT_TRUE(lit.lights.empty()); // its emitters are its lights
    EXPECT_EQ(lit.ambient, (Rgb{0, 0, 0}));
    EXPECT_TRUE(lit.validate().empty());
    const Scene dark = load_scene(write_gltf("plain.gltf", R"({"name": "plain"})", 1), o);
    EXPECT_EQ(dark.lights.size(), 3u); // key, fill and rim
    EXPECT_GT(dark.ambient.x, 0.0f);
}

// The viewer saves scenes as the file with its edits applied: the saved text must read back to
// the scene that parse_scene makes of the file and the same overrides.
TEST(SceneOverrides, JsonWithOverridesReadsBackTheSame) {
    const std::string text = R"({"camera": {"position": [1, 2, 5]},
        "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 2}],
        "materials": {"red": {"diffuse": [0.8, 0.1, 0.1], "shininess": 20}},
        "objects": [{"shape": "sphere", "material": "red"}], "render": {"spp": 2}})";
    const std::vector<SceneOverride> ov = {{"materials.red.shininess", "7"},
                                           {"lights.0.intensity", "0.5"},
                                           {"render.shading", "gouraud"},
                                           {"camera.fov", "30"}};
    RenderOptions a, b;
    const Scene with = parse_scene(text, "s.json", SHADE_TEST_DATA, a, nullptr, ov);
    const std::string saved = scene_json_with_overrides(text, "s.json", ov);
    const Scene back = parse_scene(saved, "saved.json", SHADE_TEST_DATA, b);
    ASSERT_EQ(back.materials.size(), with.materials.size());
    ASSERT_EQ(back.materials.back().name, "red");
    EXPECT_EQ(back.materials.back().shininess, 7);
    EXPECT_EQ(with.materials.back().shininess, 7);
    EXPECT_EQ(std::get<PointLight>(back.lights.at(0)).color.diffuse.x, 0.5f);
    EXPECT_EQ(back.camera.fov, with.camera.fov);
    EXPECT_EQ(back.camera.position.y, 2);
    EXPECT_EQ(b.shading, ShadingFrequency::gouraud);
    EXPECT_EQ(b.spp, 2);
    // an override that does not fit the document is an error, as for --set
    EXPECT_THROW(scene_json_with_overrides(text, "s.json", {{"lights.3.intensity", "1"}}), InputError);
}

// Overrides on a model given directly change the scene file shade makes of it, checked by the
// reader: camera.fov is read in degrees, an absent light index is an error; a no-op override
// leaves the framing camera and the rig of the direct path.
TEST(SceneOverrides, OnAModelGivenDirectly) {
    const std::filesystem::path model = std::string(SHADE_TEST_DATA) + "/quad.obj";
    RenderOptions a, b, c, d;
    const Scene direct = load_scene(model, a);
    const Scene noop = load_scene(model, b, nullptr, {{"ambient", "[0.05, 0.05, 0.05]"}});
    EXPECT_EQ(noop.camera.position, direct.camera.position);
    EXPECT_EQ(noop.camera.look_at, direct.camera.look_at);
    ASSERT_EQ(noop.lights.size(), direct.lights.size());
    EXPECT_EQ(std::get<DirectionalLight>(noop.lights[0]).direction,
              std::get<DirectionalLight>(direct.lights[0]).direction);
    const Scene narrow = load_scene(model, c, nullptr, {{"camera.fov", "30"}, {"render.shading", "gouraud"}});
    EXPECT_FLOAT_EQ(narrow.camera.fov, 3.14159265f / 6);
    EXPECT_EQ(c.shading, ShadingFrequency::gouraud);
    EXPECT_THROW(load_scene(model, d, nullptr, {{"lights.5.diffuse", "1"}}), InputError);
}

// A model given directly and its scene JSON (saved beside it) make the same scene: camera, rig
// lights, ambient, geometry.
TEST(SceneOverrides, ModelSceneJsonMatchesTheModel) {
    const std::filesystem::path model = std::string(SHADE_TEST_DATA) + "/quad.obj";
    RenderOptions a, b;
    const Scene direct = load_scene(model, a);
    const Scene via = parse_scene(model_scene_json(model), "quad.json", SHADE_TEST_DATA, b);
    EXPECT_EQ(via.triangle_count(), direct.triangle_count());
    ASSERT_EQ(via.lights.size(), direct.lights.size());
    ASSERT_FALSE(direct.lights.empty());
    for (std::size_t i = 0; i < via.lights.size(); ++i) {
        const auto& x = std::get<DirectionalLight>(via.lights[i]);
        const auto& y = std::get<DirectionalLight>(direct.lights[i]);
        EXPECT_NEAR(x.direction.x, y.direction.x, 1e-6f);
        EXPECT_NEAR(x.direction.y, y.direction.y, 1e-6f);
        EXPECT_EQ(x.color.diffuse.x, y.color.diffuse.x);
    }
    EXPECT_EQ(via.ambient.x, direct.ambient.x);
    EXPECT_EQ(via.camera.position.x, direct.camera.position.x);
    EXPECT_EQ(via.camera.look_at.z, direct.camera.look_at.z);
    EXPECT_NEAR(via.camera.fov, direct.camera.fov, 1e-6f);
}

// The viewer's model cache: a model file is read once, and again only when it changes on disk.
TEST(SceneOverrides, ModelCacheReadsAChangedFileAgain) {
    const auto dir = std::filesystem::temp_directory_path() / "shade_model_cache_test";
    std::filesystem::create_directories(dir);
    const auto obj = dir / "m.obj";
    std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    const std::string scene = R"({"objects": [{"mesh": "m.obj"}]})";
    ModelCache cache;
    RenderOptions o;
    EXPECT_EQ(parse_scene(scene, "s.json", dir, o, nullptr, {}, &cache).triangle_count(), 1u);
    // same size, same time, other content: the cache does not read it again (without it, the reader does)
    const auto time = std::filesystem::last_write_time(obj);
    std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 2 0\nf 1 2 3\n";
    std::filesystem::last_write_time(obj, time);
    EXPECT_EQ(parse_scene(scene, "s.json", dir, o, nullptr, {}, &cache).bounds().hi.y, 1);
    EXPECT_EQ(parse_scene(scene, "s.json", dir, o).bounds().hi.y, 2);
    std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n";
    std::filesystem::last_write_time(obj, std::filesystem::last_write_time(obj) + std::chrono::seconds(2));
    EXPECT_EQ(parse_scene(scene, "s.json", dir, o, nullptr, {}, &cache).triangle_count(), 2u);
    std::filesystem::remove_all(dir);
}
