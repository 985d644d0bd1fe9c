// Model files beyond OBJ: glTF 2.0 (hierarchy, strips and fans, flat normals, cameras,
// KHR_lights_punctual, material factors and extensions, Draco), COLLADA, PLY and STL through
// Assimp; and their diagnostics. Real models from ../shared/assets when it is there.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "shade/io.h"

using namespace shade;
namespace fs = std::filesystem;

namespace {
const fs::path kData = fs::path(SHADE_TEST_DATA) / "models";
const fs::path kAssets = fs::path(SHADE_ASSETS);
Bounds3 world_bounds(const Model& m) {
    Bounds3 b;
    for (const Object& o : m.objects)
        for (const Vec3& p : m.meshes[o.mesh].positions) b.extend(transform_point(o.world_from_object, p));
    return b;
}
std::string first_error(const fs::path& p) {
    try {
        load_model(p);
    } catch (const InputError& e) {
        return e.diagnostics()[0].to_string();
    }
    ADD_FAILURE() << "loaded " << p;
    return {};
}
} // namespace

TEST(Gltf, HierarchyStripsFansAndFlatNormals) {
    const Model m = load_model(kData / "strip.gltf");
    ASSERT_EQ(m.objects.size(), 2u);
    // Strip: 4 vertices, 2 triangles, counter-clockwise both (the winding alternates); flat normal +z.
    const Mesh& strip = m.meshes[m.objects[0].mesh];
    EXPECT_EQ(strip.triangle_count(), 2u);
    for (std::size_t t = 0; t < 2; ++t) {
        const std::uint32_t* i = &strip.indices[3 * t];
        EXPECT_GT(cross(strip.positions[i[1]] - strip.positions[i[0]], strip.positions[i[2]] - strip.positions[i[0]]).z,
                  0);
    }
    for (const Vec3& n : strip.normals) EXPECT_EQ(n, (Vec3{0, 0, 1}));
    EXPECT_EQ(m.meshes[m.objects[1].mesh].triangle_count(), 2u); // fan of 4
    // parent translate (1,0,0) x child scale 2: the strip spans x in [1, 3]; the fan sits at z = 5.
    const Vec3 far = transform_point(m.objects[0].world_from_object, {1, 1, 0});
    EXPECT_EQ(far, (Vec3{3, 2, 0}));
    EXPECT_EQ(transform_point(m.objects[1].world_from_object, {0, 0, 0}), (Vec3{1, 0, 5}));
    EXPECT_EQ(world_bounds(m).hi.x, 3.0f);
}

TEST(Gltf, CameraLightsAndMaterials) {
    const Model m = load_model(kData / "strip.gltf");
    ASSERT_EQ(m.cameras.size(), 1u);
    EXPECT_FLOAT_EQ(m.cameras[0].fov, 0.5f);
    EXPECT_EQ(m.cameras[0].position, (Vec3{0, 0, 10}));
    EXPECT_EQ(m.cameras[0].look_at, (Vec3{0, 0, 9})); // glTF cameras look down -z
    ASSERT_EQ(m.lights.size(), 3u);
    const auto& point = std::get<PointLight>(m.lights[0]);
    EXPECT_EQ(point.position, (Vec3{0, 3, 0}));
    EXPECT_NEAR(point.color.diffuse.x, 1.0f, 1e-6f); // 683 cd -> 1
    EXPECT_NEAR(point.color.diffuse.z, 0.25f, 1e-6f);
    const auto& spot = std::get<SpotLight>(m.lights[1]);
    EXPECT_NEAR(spot.cutoff, 0.6f, 1e-6f);
    EXPECT_NEAR(spot.direction.y, -1.0f, 1e-5f); // rotated -90 degrees about x: -z becomes -y
    ASSERT_TRUE(spot.inner_cutoff);              // glTF's smooth fade, exactly
    EXPECT_NEAR(*spot.inner_cutoff, 0.2f, 1e-6f);
    EXPECT_EQ(spot.exponent, 0.0f);
    EXPECT_NEAR(std::get<DirectionalLight>(m.lights[2]).direction.z, -1.0f, 1e-6f);
    const Material& gold = m.materials[0];
    EXPECT_EQ(gold.name, "gold-ish");
    EXPECT_EQ(gold.model, ReflectionModel::pbr);
    EXPECT_EQ(gold.base_color, (Rgb{1, 0.5f, 0}));
    EXPECT_EQ(gold.metallic, 1.0f);
    EXPECT_EQ(gold.roughness, 0.5f);
    EXPECT_NEAR(gold.emission.z, 0.6f, 1e-6f); // x emissive strength 2
    EXPECT_FLOAT_EQ(gold.ior, 1.4f);
    // Forced to Blinn-Phong (--model): metallic gives no diffuse, F0 = base colour as ks.
    const Material classic = convert_model(gold, ReflectionModel::blinn_phong);
    EXPECT_EQ(classic.diffuse, (Rgb{0, 0, 0}));
    EXPECT_EQ(classic.specular, (Rgb{1, 0.5f, 0}));
    EXPECT_NEAR(classic.shininess, 2 / std::pow(0.25f, 2.0f) - 2, 1e-3f); // alpha = roughness^2
    const Material back = convert_model(classic, ReflectionModel::pbr);
    EXPECT_NEAR(back.roughness, 0.5f, 1e-5f); // the exponent maps back to the roughness
    const Material& glass = m.materials[1];
    EXPECT_EQ(glass.transmission, (Rgb{1, 1, 1}));
    EXPECT_EQ(glass.fresnel, FresnelMode::dielectric);
}

TEST(Gltf, BrokenFilesAreErrors) {
    EXPECT_NE(first_error(kData / "bad_accessor.gltf").find("accessor 0 reaches past the end of its buffer"),
              std::string::npos);
    EXPECT_NE(first_error(kData / "broken.gltf").find("not a readable glTF file"), std::string::npos);
    EXPECT_NE(first_error(kData / "missing.glb").find("cannot open file"), std::string::npos);
    EXPECT_NE(first_error(kData / "strip.fbx").find("unknown model format"), std::string::npos);
}

TEST(Assimp, StlAndPly) {
    const Model stl = load_model(kData / "tri.stl");
    ASSERT_EQ(stl.objects.size(), 1u);
    EXPECT_EQ(stl.meshes[0].triangle_count(), 2u);
    const Model ply = load_model(kData / "quad.ply");
    EXPECT_EQ(ply.meshes[0].triangle_count(), 2u);
    const Bounds3 b = world_bounds(ply);
    EXPECT_EQ(b.hi.x, 2.0f);
    EXPECT_EQ(b.hi.y, 3.0f);
    EXPECT_NE(first_error(kData / "garbage.ply").find("garbage.ply"), std::string::npos);
}

TEST(ModelsInScenes, PlacedWithATransformAndLightsMoveAlong) {
    RenderOptions o;
    const Scene s =
        parse_scene(R"({"objects": [{"mesh": "models/strip.gltf", "transform": {"translate": [0, 10, 0]}}]})", "s.json",
                    SHADE_TEST_DATA, o);
    ASSERT_EQ(s.objects.size(), 2u);
    EXPECT_EQ(transform_point(s.objects[0].world_from_object, {0, 0, 0}), (Vec3{1, 10, 0}));
    EXPECT_EQ(std::get<PointLight>(s.lights[0]).position, (Vec3{0, 13, 0}));
    EXPECT_EQ(s.materials[s.objects[0].material].name, "models/strip.gltf:gold-ish");
    RenderOptions m;
    const Scene direct = load_scene(kData / "strip.gltf", m); // a model given directly keeps its camera and lights
    EXPECT_FLOAT_EQ(direct.camera.fov, 0.5f);
    EXPECT_EQ(direct.lights.size(), 3u);
}

// All of a glTF's cameras, in node order; a model given directly is seen through the first, the
// N-th (RenderOptions::model_camera) or, with -1, the framing camera as for a file without any.
TEST(Models, CamerasInNodeOrderAndTheOnePicked) {
    const Model m = load_model(kData / "cameras" / "two_cameras.gltf");
    ASSERT_EQ(m.cameras.size(), 2u);
    EXPECT_EQ(m.cameras[0].position, (Vec3{0.5f, 0.5f, 1.2f})); // the node translations
    EXPECT_EQ(m.cameras[1].position, (Vec3{0.3f, 0.6f, 5}));
    EXPECT_FLOAT_EQ(m.cameras[1].fov, 0.5f);
    RenderOptions first, second, framed, none;
    second.model_camera = 2;
    framed.model_camera = -1;
    EXPECT_EQ(load_scene(kData / "cameras" / "two_cameras.gltf", first).camera.position, m.cameras[0].position);
    EXPECT_EQ(load_scene(kData / "cameras" / "two_cameras.gltf", second).camera.position, m.cameras[1].position);
    EXPECT_EQ(load_scene(kData / "cameras" / "two_cameras.gltf", framed).camera.position,
              load_scene(kData / "cameras" / "no_camera.gltf", none).camera.position);
    RenderOptions third;
    third.model_camera = 3;
    EXPECT_THROW(load_scene(kData / "cameras" / "two_cameras.gltf", third), InputError);
}

// A Z-up model (RenderOptions::z_up) is turned to +y up: its bounds are those of the same wedge
// turned by hand, (x, y, z) -> (x, z, -y), in wedge_yup.obj, and so is its framing camera.
TEST(Models, ZUpTurnedToYUp) {
    RenderOptions z, y;
    z.z_up = true;
    const Scene turned = load_scene(kData / "zup" / "wedge_zup.obj", z);
    const Scene by_hand = load_scene(kData / "zup" / "wedge_yup.obj", y);
    const Bounds3 a = turned.bounds(), b = by_hand.bounds();
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(a.lo[i], b.lo[i], 1e-6f);
        EXPECT_NEAR(a.hi[i], b.hi[i], 1e-6f);
        EXPECT_NEAR(turned.camera.position[i], by_hand.camera.position[i], 1e-5f);
    }
}

TEST(ModelAssets, KhronosSamplesDracoAndTheDuck) {
    if (!fs::exists(kAssets / "gltf")) GTEST_SKIP() << "shared assets not found at " << kAssets << " (optional)";
    // The three packagings of BoxTextured (external buffer, binary, data URI) give one geometry.
    const Model a = load_model(kAssets / "gltf" / "BoxTextured-glTF" / "BoxTextured.gltf");
    const Model b = load_model(kAssets / "gltf" / "BoxTextured-glTF-Binary" / "BoxTextured.glb");
    const Model c = load_model(kAssets / "gltf" / "BoxTextured-glTF-Embedded" / "BoxTextured.gltf");
    for (const Model* m : {&a, &b, &c}) {
        ASSERT_EQ(m->meshes.size(), 1u);
        EXPECT_EQ(m->meshes[0].triangle_count(), 12u);
        const Bounds3 bb = world_bounds(*m);
        EXPECT_NEAR(bb.hi.x - bb.lo.x, 1.0f, 1e-5f);
    }
    EXPECT_EQ(a.meshes[0].positions, b.meshes[0].positions);
    EXPECT_EQ(a.meshes[0].positions, c.meshes[0].positions);
    // Draco-compressed meshes decode (KHR_draco_mesh_compression).
    const Model suzi = load_model(kAssets / "gltf" / "pmndrs_draco" / "suzi.glb");
    EXPECT_GT(suzi.meshes[0].triangle_count(), 10000u);
    const Model bunny = load_model(kAssets / "gltf" / "pmndrs_draco" / "bunny.glb");
    EXPECT_GT(bunny.meshes[0].triangle_count(), 5000u);
    // Triangles, strips and fans of the asset generator cover the same square.
    for (const char* n : {"04", "05", "06"}) {
        const Model pm = load_model(kAssets / "gltf" / "glTF-Asset-Generator" / "Mesh_PrimitiveMode" /
                                    (std::string("Mesh_PrimitiveMode_") + n + ".gltf"));
        EXPECT_EQ(pm.meshes[0].triangle_count(), 2u) << n;
    }
    // The COLLADA duck: 4212 triangles, a directional light, its camera's yfov of 37.8492 degrees.
    const Model duck = load_model(kAssets / "collada" / "duck.dae");
    std::size_t tris = 0;
    for (const Object& o : duck.objects) tris += duck.meshes[o.mesh].triangle_count();
    EXPECT_EQ(tris, 4212u);
    ASSERT_EQ(duck.lights.size(), 1u);
    EXPECT_TRUE(std::holds_alternative<DirectionalLight>(duck.lights[0]));
    ASSERT_FALSE(duck.cameras.empty());
    EXPECT_NEAR(degrees(duck.cameras[0].fov), 37.8492f, 0.5f);
    EXPECT_NE(first_error(kAssets / "collada" / "cameras.dae").find("no meshes"), std::string::npos);
}

TEST(ModelsInScenes, OverrideMaterialsByName) {
    RenderOptions o;
    const Scene s = parse_scene(R"({"materials": {"red": {"diffuse": [1, 0, 0]}},
        "objects": [{"mesh": "models/strip.gltf", "override_materials": {"glass": "red"}}]})",
                                "s.json", SHADE_TEST_DATA, o);
    EXPECT_EQ(s.materials[s.objects[0].material].name, "models/strip.gltf:gold-ish"); // kept
    EXPECT_EQ(s.materials[s.objects[1].material].name, "red");                        // replaced
    try {
        parse_scene(R"({"objects": [{"mesh": "models/strip.gltf", "override_materials": {"glas": "red"}}]})", "s.json",
                    SHADE_TEST_DATA, o);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("the model has no material 'glas' (did you mean 'glass'?)"),
                  std::string::npos)
            << e.what();
    }
}

TEST(ModelSafety, ReferencesMayNotEscapeTheModelsFolder) {
    EXPECT_EQ(load_model(kData / "external.gltf").meshes.size(), 2u); // a buffer beside the file is fine
    EXPECT_NE(first_error(kData / "escape" / "escape.gltf").find("outside the model's folder"), std::string::npos);
    // A material library outside the folder is not read: a warning, and the default material.
    Warnings w;
    const Model confined = load_model(kData / "escape" / "escape.obj", kDefaultCreaseAngle, &w);
    ASSERT_FALSE(w.empty());
    EXPECT_NE(w[0].message.find("'../../mtl/illum.mtl' lies outside the model's folder (pass --allow-outside-paths"),
              std::string::npos)
        << w[0].message;
    EXPECT_EQ(confined.materials[0].shininess, Material{}.shininess);
    EXPECT_EQ(load_model(kData / "escape" / "escape.gltf", kDefaultCreaseAngle, nullptr, true).meshes.size(), 2u);
    const Model obj = load_model(kData / "escape" / "escape.obj", kDefaultCreaseAngle, nullptr, true);
    EXPECT_EQ(obj.materials[0].shininess, 50); // glossy, from the library outside
}

namespace {
// A copy of the valid strip glTF (data URI) with `from` replaced by `to`, written to a temp file.
fs::path gltf_variant(const std::string& name, const std::string& from, const std::string& to) {
    std::ifstream in(kData / "bad_accessor.gltf");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("\"count\": 400"), 12, "\"count\": 4"); // the valid file
    if (!from.empty()) {
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        text.replace(at, from.size(), to);
    }
    const fs::path dir = fs::temp_directory_path() / "shade_value_checks";
    fs::create_directories(dir);
    std::ofstream(dir / name) << text;
    return dir / name;
}
} // namespace

TEST(Gltf, ValuesOutsideTheSceneReadersRangesAreErrors) {
    // The valid file loads; each variant breaks one value that would make NaN or inf pixels.
    EXPECT_EQ(load_model(gltf_variant("ok.gltf", "", "")).materials.size(), 3u);
    EXPECT_NE(first_error(gltf_variant("huge.gltf", "\"baseColorFactor\": [1, 0.5", "\"baseColorFactor\": [1, 1e308"))
                  .find("material 'gold-ish'.baseColorFactor[1]: 1e+308 is out of range, expected a number in [0, "
                        "1e+30]"),
              std::string::npos);
    EXPECT_NE(first_error(gltf_variant("neg.gltf", "\"emissiveFactor\": [0.1", "\"emissiveFactor\": [-0.1"))
                  .find("emissiveFactor[0]: -0.1 is out of range"),
              std::string::npos);
    EXPECT_NE(first_error(gltf_variant("light.gltf", "\"intensity\": 683}", "\"intensity\": -683}"))
                  .find(".intensity: -683 is out of range"),
              std::string::npos);
    EXPECT_NE(first_error(gltf_variant("overflow.gltf",
                                       "\"translation\": [1, 0, 0], \"children\": [1, 2]}, {\"name\": \"strip\", "
                                       "\"mesh\": 0, \"scale\": [2, 2, 2]",
                                       "\"scale\": [1e20, 1e20, 1e20], \"children\": [1, 2]}, {\"name\": \"strip\", "
                                       "\"mesh\": 0, \"scale\": [1e20, 1e20, 1e20]"))
                  .find("transform (with its parents') overflows"),
              std::string::npos);
    // A scale of 1e20 alone is fine: only the product overflows.
    EXPECT_NO_THROW(load_model(gltf_variant("parent.gltf", "\"translation\": [1, 0, 0]",
                                            "\"translation\": [1, 0, 0], \"scale\": [1e20, 1e20, 1e20]")));
    // An inner cone wider than the outer one: a warning, and a hard edge.
    Warnings w;
    const Model m = load_model(gltf_variant("cone.gltf", "\"innerConeAngle\": 0.2, \"outerConeAngle\": 0.6",
                                            "\"innerConeAngle\": 0.9, \"outerConeAngle\": 0.6"),
                               kDefaultCreaseAngle, &w);
    const auto& spot = std::get<SpotLight>(m.lights[1]);
    EXPECT_NEAR(*spot.inner_cutoff, spot.cutoff, 1e-6f);
    bool warned = false;
    for (const auto& d : w) warned |= d.message.find("innerConeAngle 0.9") != std::string::npos;
    EXPECT_TRUE(warned);
}

TEST(Assimp, NegativeColladaColoursAreErrors) {
    // A minimal COLLADA triangle whose Phong diffuse colour is written by the test: a negative
    // component is an error naming the material, as the scene reader's colour range says.
    const auto write = [](const std::string& name, const std::string& color) {
        const fs::path dir = fs::temp_directory_path() / "shade_value_checks";
        fs::create_directories(dir);
        std::string text = R"DAE(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><up_axis>Y_UP</up_axis></asset>
  <library_effects>
    <effect id="fx"><profile_COMMON><technique sid="t"><phong>
      <diffuse><color>0.5 -0.5 0.5 1</color></diffuse>
    </phong></technique></profile_COMMON></effect>
  </library_effects>
  <library_materials><material id="mat" name="mat"><instance_effect url="#fx"/></material></library_materials>
  <library_geometries>
    <geometry id="g"><mesh>
      <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>
        <technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
      <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
      <triangles material="m" count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"><bind_material><technique_common><instance_material symbol="m" target="#mat"/></technique_common></bind_material></instance_geometry></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)DAE";
        text.replace(text.find("0.5 -0.5 0.5"), 12, color);
        std::ofstream(dir / name) << text;
        return dir / name;
    };
    EXPECT_NEAR(load_model(write("ok.dae", "0.5 0.25 0.5")).materials[0].diffuse.y, 0.25f, 1e-6f);
    EXPECT_NE(first_error(write("neg.dae", "0.5 -0.5 0.5"))
                  .find("material 'mat' diffuse[1]: -0.5 is out of range, expected a number in [0, 1e+30]"),
              std::string::npos);
}
