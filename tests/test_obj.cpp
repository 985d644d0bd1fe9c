// The OBJ reader: faces, indices, normals as given or generated, and strict diagnostics.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "io/obj_data.h"
#include "shade/io.h"

using namespace shade;

namespace {
Diagnostic first_error(std::string_view text) {
    try {
        parse_obj(text, "m.obj");
    } catch (const InputError& e) {
        return e.diagnostics()[0];
    }
    ADD_FAILURE() << "no error for: " << text;
    return {};
}
} // namespace

TEST(Obj, PolygonsAreFanTriangulated) {
    const Mesh m = parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nf 1 2 3 4 5\n", "m.obj");
    EXPECT_EQ(m.triangle_count(), 3u);
    for (const Vec3& n : m.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f); // generated from the faces
}

TEST(Obj, NegativeIndicesAndAllFaceForms) {
    const Mesh m = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                             "f -3 -2 -1\nf 1/1 2/2 3/3\nf 1//1 2//1 3//1\nf 1/1/1 2/2/1 3/3/1\n",
                             "m.obj");
    EXPECT_EQ(m.triangle_count(), 4u);
}

TEST(Obj, NormalsAreUsedPerFaceVertexAsGiven) {
    const Mesh m = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 1 0 0\nvn 0 1 0\nf 1//1 2//2 3//3\n", "m.obj");
    ASSERT_EQ(m.triangle_count(), 1u);
    EXPECT_EQ(m.normals[m.indices[0]], (Vec3{0, 0, 1}));
    EXPECT_EQ(m.normals[m.indices[1]], (Vec3{1, 0, 0}));
    EXPECT_EQ(m.normals[m.indices[2]], (Vec3{0, 1, 0}));
}

TEST(Obj, CommentsBlankLinesGroupsAndNoFinalNewline) {
    Warnings w;
    const Mesh m = parse_obj("# c\n\no a\ng b\ns 1\nusemtl x\nmtllib x.mtl\nv 0 0 0 # trailing\nv 1 0 0\r\nv 0 1 0\n"
                             "cstype bezier\nf 1 2 3",
                             "m.obj", kDefaultCreaseAngle, &w);
    EXPECT_EQ(m.triangle_count(), 1u);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].message.find("cstype"), std::string::npos);
}

TEST(ObjDiagnostics, BadNumbersIndicesAndNaN) {
    Diagnostic d = first_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n");
    EXPECT_EQ(d.line, 4);
    EXPECT_EQ(d.column, 7);
    EXPECT_NE(d.message.find("index 0 is invalid"), std::string::npos);
    d = first_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    EXPECT_NE(d.message.find("out of range"), std::string::npos);
    d = first_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n");
    EXPECT_NE(d.message.find("out of range"), std::string::npos);
    d = first_error("v 0 0 0\nv 1 0x 0\n");
    EXPECT_EQ(d.line, 2);
    EXPECT_EQ(d.column, 5);
    EXPECT_NE(d.message.find("'0x'"), std::string::npos);
    EXPECT_NE(first_error("v nan 0 0\n").message.find("finite"), std::string::npos);
    EXPECT_NE(first_error("v inf 0 0\n").message.find("finite"), std::string::npos);
    EXPECT_NE(first_error("v 1e999 0 0\n").message.find("finite"), std::string::npos);
    EXPECT_NE(first_error("v 0 0\n").message.find("expected 3 to 7 numbers"), std::string::npos);
    EXPECT_NE(first_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").message.find("at least 3"), std::string::npos);
    EXPECT_NE(first_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/x\n").message.find("integer"), std::string::npos);
    EXPECT_NE(first_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//2 2 3\n").message.find("normal index"), std::string::npos);
    EXPECT_NE(first_error("v 0 0 0\n").message.find("no faces"), std::string::npos);
}

TEST(ObjDiagnostics, AllErrorsCollected) {
    try {
        parse_obj("v a 0 0\nv 0 b 0\nv 0 0 c\nf 1 2 3\n", "m.obj");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.diagnostics().size(), 3u);
    }
}

TEST(ObjAssets, ParserCasesLoad) {
    const std::filesystem::path dir = std::filesystem::path(SHADE_ASSETS) / "obj_mtl" / "parser_cases";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared assets not found at " << dir << " (optional)";
    int loaded = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".obj") continue;
        SCOPED_TRACE(e.path().string());
        if (e.path().filename() == "number_formats.obj") {
            // "3.1+e2" and "3.1-e2" are not numbers: strict parsing names each of them.
            try {
                load_obj(e.path());
                ADD_FAILURE() << "malformed numbers accepted";
            } catch (const InputError& err) {
                std::vector<int> lines;
                for (const auto& d : err.diagnostics()) lines.push_back(d.line);
                EXPECT_EQ(lines, (std::vector<int>{11, 12, 13, 15, 16, 17}));
            }
            continue;
        }
        const Mesh m = load_obj(e.path());
        EXPECT_GT(m.triangle_count(), 0u);
        ++loaded;
    }
    EXPECT_GE(loaded, 5);
}

TEST(ObjAssets, RealModelsHaveTheirTriangleCounts) {
    const std::filesystem::path dir = std::filesystem::path(SHADE_ASSETS) / "meshes";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared assets not found at " << dir << " (optional)";
    EXPECT_EQ(load_obj(dir / "teapot" / "teapot_npm_tri.obj").triangle_count(), 992u);
    EXPECT_EQ(load_obj(dir / "bunny" / "bunny_npm_1839v.obj").triangle_count(), 3674u);
    EXPECT_EQ(load_obj(dir / "suzanne" / "suzanne.obj").triangle_count(), 3872u);
}

TEST(Mtl, IlluminationModelsMapToMaterials) {
    Warnings w;
    const Model m = load_obj_model(std::string(SHADE_TEST_DATA) + "/mtl/illum.obj", kDefaultCreaseAngle, &w);
    // One mesh per material in order of first use; "unlit" used twice is one group.
    ASSERT_EQ(m.meshes.size(), 8u);
    EXPECT_EQ(m.meshes[0].triangle_count(), 2u);
    const auto& unlit = m.materials[0];
    EXPECT_EQ(unlit.name, "unlit");
    EXPECT_EQ(unlit.emission, (Rgb{0.2f, 0.4f, 0.6f})); // illum 0: the colour, unlit
    EXPECT_EQ(unlit.diffuse, (Rgb{0, 0, 0}));
    const auto& matte = m.materials[1];
    EXPECT_EQ(matte.model, ReflectionModel::lambert); // illum 1: no highlight
    EXPECT_EQ(matte.ambient, (Rgb{0.1f, 0.1f, 0.1f}));
    const auto& glossy = m.materials[2];
    EXPECT_EQ(glossy.model, ReflectionModel::blinn_phong);
    EXPECT_EQ(glossy.ambient, glossy.diffuse); // Ka defaults to Kd
    EXPECT_EQ(glossy.shininess, 50);
    EXPECT_EQ(glossy.emission, (Rgb{0, 0, 0.5f}));
    EXPECT_EQ(m.materials[3].reflection, (Rgb{0.9f, 0.8f, 0.7f}));      // illum 3: mirror weight Ks
    EXPECT_EQ(m.materials[4].transmission, (Rgb{0.75f, 0.75f, 0.75f})); // illum 4: 1 - d
    EXPECT_EQ(m.materials[5].fresnel, FresnelMode::schlick);            // illum 5: Fresnel mirror
    EXPECT_EQ(*m.materials[5].f0, (Rgb{0.04f, 0.04f, 0.04f}));
    const auto& glass = m.materials[6];
    EXPECT_EQ(glass.fresnel, FresnelMode::dielectric); // illum 7: refraction with Fresnel
    EXPECT_FLOAT_EQ(glass.ior, 1.33f);
    EXPECT_EQ(glass.transmission, (Rgb{0.9f, 1, 0.9f}));
    EXPECT_EQ(m.materials[7].name, "nowhere"); // unknown: the default, with a warning
    bool warned = false;
    for (const auto& d : w) warned |= d.message.find("no material named 'nowhere'") != std::string::npos;
    EXPECT_TRUE(warned);
}

TEST(Mtl, MissingLibraryIsAWarningAndBadNumbersAreErrors) {
    Warnings w;
    const Model m = load_obj_model(std::string(SHADE_TEST_DATA) + "/mtl/nolib.obj", kDefaultCreaseAngle, &w);
    ASSERT_EQ(m.meshes.size(), 1u);
    ASSERT_FALSE(w.empty());
    EXPECT_NE(w[0].message.find("'missing.mtl' not found"), std::string::npos);
    try {
        load_obj_model(std::string(SHADE_TEST_DATA) + "/mtl/badlib.obj");
        FAIL();
    } catch (const InputError& e) {
        ASSERT_EQ(e.diagnostics().size(), 2u);
        EXPECT_EQ(e.diagnostics()[0].line, 2);
        EXPECT_EQ(e.diagnostics()[0].column, 6);
        EXPECT_NE(e.diagnostics()[0].file.find("bad.mtl"), std::string::npos);
        EXPECT_EQ(e.diagnostics()[1].line, 3);
    }
}

TEST(Mtl, SceneMeshesKeepOrOverrideTheirMaterials) {
    RenderOptions o;
    const Scene kept = parse_scene(R"({"objects": [{"mesh": "mtl/illum.obj"}]})", "s.json", SHADE_TEST_DATA, o);
    EXPECT_EQ(kept.objects.size(), 8u);
    EXPECT_EQ(kept.materials[kept.objects[2].material].name, "mtl/illum.obj:glossy");
    const Scene over = parse_scene(R"({"materials": {"red": {"diffuse": [1, 0, 0]}},
                                       "objects": [{"mesh": "mtl/illum.obj", "material": "red"}]})",
                                   "s.json", SHADE_TEST_DATA, o);
    EXPECT_EQ(over.objects.size(), 8u);
    for (const Object& obj : over.objects) EXPECT_EQ(over.materials[obj.material].name, "red");
}

TEST(MtlAssets, CornellBoxAndParserCases) {
    const std::filesystem::path dir = std::filesystem::path(SHADE_ASSETS);
    if (!std::filesystem::exists(dir / "meshes")) GTEST_SKIP() << "shared assets not found at " << dir << " (optional)";
    const Model box = load_obj_model(dir / "meshes" / "cornell_box" / "CornellBox-Original.obj");
    auto find = [&](const std::string& n) -> const Material* {
        for (const Material& m : box.materials)
            if (m.name == n) return &m;
        return nullptr;
    };
    ASSERT_NE(find("leftWall"), nullptr);
    EXPECT_EQ(find("leftWall")->diffuse, (Rgb{0.63f, 0.065f, 0.05f}));
    ASSERT_NE(find("light"), nullptr);
    EXPECT_EQ(find("light")->emission, (Rgb{17, 12, 4}));
    EXPECT_FLOAT_EQ(find("tallBox")->shininess, 10);
    // Material names with spaces; a usemtl naming a material the library lacks.
    const Model spaces = load_obj_model(dir / "obj_mtl" / "parser_cases" / "box_mat_with_spaces.obj");
    EXPECT_EQ(spaces.materials[0].name, "Material name with many, many spaces");
    Warnings w;
    const Model usemtl = load_obj_model(dir / "obj_mtl" / "parser_cases" / "cube_usemtl.obj", kDefaultCreaseAngle, &w);
    EXPECT_GE(usemtl.meshes.size(), 2u);
    bool mtl3 = false;
    for (const auto& d : w) mtl3 |= d.message.find("'mtl3'") != std::string::npos;
    EXPECT_TRUE(mtl3);
}

TEST(Obj, SmoothingGroups) {
    // Two faces folded by 90 degrees (more than the 60-degree crease): without `s` they stay
    // faceted; in one smoothing group they share the averaged normal; `s off` is flat.
    const std::string base = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
    const Mesh plain = parse_obj(base + "f 1 2 3\nf 1 4 2\n", "m.obj");
    EXPECT_EQ(plain.positions.size(), 6u);
    const Mesh smooth = parse_obj(base + "s 1\nf 1 2 3\nf 1 4 2\n", "m.obj");
    EXPECT_EQ(smooth.positions.size(), 4u);
    for (const Vec3& n : smooth.normals) EXPECT_NEAR(length(n), 1.0f, 1e-5f);
    const Mesh split = parse_obj(base + "s 1\nf 1 2 3\ns 2\nf 1 4 2\n", "m.obj");
    EXPECT_EQ(split.positions.size(), 6u);
    const Mesh off = parse_obj(base + "s off\nf 1 2 3\nf 1 4 2\n", "m.obj");
    EXPECT_EQ(off.positions.size(), 6u);
    EXPECT_NE(first_error(base + "s x\nf 1 2 3\n").message.find("smoothing group"), std::string::npos);
}

// ---- the fast reader against the reference reader (two independent code paths) ------------

namespace {
// A varied, valid OBJ text: every face form, negative indices, polygons, comments, CRLF, vertex
// colours, 1-3 texture coordinates, materials reused, smoothing groups, names with spaces,
// attributes defined between faces (so "defined so far" moves), missing normals.
std::string varied_obj(int pieces, bool smoothing) {
    std::string s = "# generated\nmtllib a lib.mtl\r\n";
    int nv = 0;
    for (int p = 0; p < pieces; ++p) {
        const float x = static_cast<float>(p);
        s += "v " + std::to_string(x) + " 0 0\nv " + std::to_string(x + 1) + " 0 0.5 1 0.5 0\n";
        s += "v " + std::to_string(x) + " 1 +0.25\t\nv " + std::to_string(x + 1) + " 1.5 0 1\n";
        s += "vt 0.5\nvt 0.25 0.75\nvt 1 1 0\nvt 0 1\nvn 0 0 1\nvn 0 0.6 0.8\n";
        nv += 4;
        s += p % 3 == 0 ? "usemtl red\n" : p % 3 == 1 ? "usemtl blue glass\n" : "usemtl red\n";
        if (smoothing) s += p % 2 ? "s off\n" : "s " + std::to_string(p % 4 + 1) + "\n";
        s += "o piece" + std::to_string(p) + "\ng g" + std::to_string(p) + "\n";
        s += "f -4/-4/-2 -3/-3/-1 -2/-2/-2 -1/-1/-1 # quad\n";
        s += "f " + std::to_string(nv - 3) + "//" + std::to_string(2 * p + 1) + " " + std::to_string(nv - 2) + "//" +
             std::to_string(2 * p + 2) + " " + std::to_string(nv) + "//" + std::to_string(2 * p + 1) + "\r\n";
        s += "f " + std::to_string(nv - 3) + "/1 -3/2 " + std::to_string(nv - 1) + "/\n\n   \n";
        s += "f -4 -3 -1\nl 1 2\np 1\n";
        s += "f " + std::to_string(nv - 3) + "/1/ " + std::to_string(nv - 2) + "/2/ -1/3/1\n";
    }
    return s;
}
} // namespace

TEST(ObjFast, EqualsTheReferenceReaderForAnyChunking) {
    for (bool smoothing : {false, true}) {
        const std::string text = varied_obj(40, smoothing);
        const obj::Data ref = obj::read_reference(text, "m.obj", nullptr);
        ASSERT_EQ(ref.smoothing_groups, smoothing);
        ASSERT_EQ(ref.groups.size(), 2u);
        for (std::size_t chunks : {1, 2, 3, 7, 64, 100000}) {
            const auto fast = obj::read_fast(text, chunks);
            ASSERT_TRUE(fast.has_value()) << chunks;
            EXPECT_TRUE(*fast == ref) << chunks << " chunks";
        }
    }
}

TEST(ObjFast, GivesUpOnAnythingTheReferenceReportsOrWarnsAbout) {
    const std::string ok = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (std::string bad : {"f 1 2 4\n",
                            "f 1 2 -4\n",
                            "f 0 1 2\n",
                            "f 1 2\n",
                            "f 1/9 2 3\n",
                            "f 1//1 2 3\n",
                            "f 1 2 3/1/1/1\n",
                            "f 1 2 x\n",
                            "f 99999999999999999999 1 2\n",
                            "v 1 2\n",
                            "v 1 2 3 4 5 6 7 8\n",
                            "vn 1 2\n",
                            "v 1 nan 0\n",
                            "v 1 1e99 0\n",
                            "vt\n",
                            "s\n",
                            "s 1 2\n",
                            "s -1\n",
                            "vp 0.5\nf 1 2 3\n",
                            "curv 0 1\n",
                            "f 1 2 3\ncstype bezier\n"}) {
        const std::string text = ok + bad;
        for (std::size_t chunks : {1, 3}) EXPECT_FALSE(obj::read_fast(text, chunks).has_value()) << bad;
    }
    EXPECT_FALSE(obj::read_fast("v 0 0 0\n# no faces\n", 1).has_value()); // the reference says "no faces"
    // What the reference accepts, the fast reader accepts: the same file with a clean tail.
    EXPECT_TRUE(obj::read_fast(ok + "f 1 2 3\n", 3).has_value());
}

TEST(ObjFast, IndexedMeshEqualsTheValueBuiltMesh) {
    // Positions shared by corners with several normals and uvs, a zero-length normal (face normal
    // instead), -0 against +0, and a degenerate triangle: build_mesh by index and by value agree.
    const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 2, 0}};
    const std::vector<Vec3> n{{0, 0, 2}, {0, 0, 1}, {1, 0, 0}, {0, 0, 0}, {-0.0f, 0, 1}};
    const std::vector<Vec2> uv{{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    std::vector<IndexedCorner> ic;
    for (int t = 0; t < 60; ++t) {
        const std::uint32_t a = t % 4, b = (t + 1) % 4, c = (t % 5 == 4) ? 4 : (t + 2) % 4;
        ic.push_back({a, t % 3 == 0 ? -1 : t % 4, t % 5});
        ic.push_back({b, t % 4, (t + 1) % 5});
        ic.push_back({c, (t + 2) % 4, (t * 7) % 5});
    }
    ic.push_back({0, 0, 0}), ic.push_back({1, 0, 0}), ic.push_back({4, 0, 0}); // collinear-ish, kept if area > 0
    ic.push_back({0, 0, 0}), ic.push_back({0, 0, 0}), ic.push_back({1, 0, 0}); // degenerate
    std::vector<MeshCorner> mc;
    for (const IndexedCorner& c : ic)
        mc.push_back({c.position, n[static_cast<std::size_t>(c.normal)],
                      c.uv >= 0 ? std::optional(uv[static_cast<std::size_t>(c.uv)]) : std::nullopt});
    const Mesh by_value = build_mesh(p, mc, kDefaultCreaseAngle);
    const Mesh by_index = build_mesh(p, n, uv, ic, kDefaultCreaseAngle);
    EXPECT_EQ(by_index.indices, by_value.indices);
    EXPECT_EQ(by_index.positions, by_value.positions);
    EXPECT_EQ(by_index.normals, by_value.normals);
    EXPECT_EQ(by_index.uvs, by_value.uvs);
    ASSERT_EQ(by_index.tangents.size(), by_value.tangents.size());
    for (std::size_t i = 0; i < by_index.tangents.size(); ++i) {
        const Vec4 a = by_index.tangents[i], b = by_value.tangents[i];
        EXPECT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w) << i;
    }
    EXPECT_LT(by_index.positions.size(), ic.size()); // vertices were shared
}

TEST(ObjAssets, FastReaderEqualsTheReferenceOnEverySharedObj) {
    const std::filesystem::path dir = std::filesystem::path(SHADE_ASSETS);
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared assets not found at " << dir << " (optional)";
    int compared = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        if (e.path().extension() != ".obj" || e.file_size() > (64u << 20)) continue;
        SCOPED_TRACE(e.path().string());
        const std::string text = read_text_file(e.path());
        std::optional<obj::Data> ref;
        try {
            ref = obj::read_reference(text, e.path().string(), nullptr);
        } catch (const InputError&) {
            EXPECT_FALSE(obj::read_fast(text, 4).has_value()); // rejected files go to the reference
            continue;
        }
        if (const auto fast = obj::read_fast(text, 4)) {
            EXPECT_TRUE(*fast == *ref);
            ++compared;
        }
    }
    EXPECT_GE(compared, 3);
}

namespace {
// A one-triangle OBJ using material "m" of an MTL with `mtl` as its body, in a temp folder.
std::filesystem::path obj_with_mtl(const std::string& name, const std::string& mtl) {
    const auto dir = std::filesystem::temp_directory_path() / "shade_mtl_checks";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / (name + ".mtl")) << "newmtl m\n" << mtl;
    std::ofstream(dir / (name + ".obj")) << "mtllib " << name << ".mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
    return dir / (name + ".obj");
}
std::string mtl_error(const std::filesystem::path& p) {
    try {
        load_obj_model(p);
    } catch (const InputError& e) {
        return e.diagnostics()[0].to_string();
    }
    ADD_FAILURE() << "loaded " << p;
    return {};
}
} // namespace

TEST(Mtl, NsZeroMeansNoHighlightAsInBlender) {
    // 3ds Max writes Ns 0 with Ks 0.9: Blender's importer makes that roughness 1 (no visible
    // highlight); the exponent 0 would add Ks wherever the light reaches.
    const Model m = load_obj_model(obj_with_mtl("ns0", "Kd 0.5 0.5 0.5\nKs 0.9 0.9 0.9\nNs 0\nillum 2\n"));
    EXPECT_EQ(m.materials[0].specular, (Rgb{0, 0, 0}));
    EXPECT_EQ(m.materials[0].diffuse, (Rgb{0.5f, 0.5f, 0.5f}));
    // A surface lit head-on shows its diffuse term only: kd n.l, no white blob.
    PointLight p;
    p.position = {0, 0, 2};
    const Light l = p;
    const Rgb c = surface_color(m.materials[0], {0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {{0, 0, 0}, std::span(&l, 1)});
    EXPECT_NEAR(c.x, 0.5f / 4, 1e-6f); // kd x 1/d^2
    // Ns 1 keeps its (broad) highlight; the mirror weight of illum 3 still comes from Ks.
    EXPECT_EQ(load_obj_model(obj_with_mtl("ns1", "Ks 0.9 0.9 0.9\nNs 1\n")).materials[0].specular,
              (Rgb{0.9f, 0.9f, 0.9f}));
    EXPECT_EQ(load_obj_model(obj_with_mtl("ns0r", "Ks 0.9 0.9 0.9\nNs 0\nillum 3\n")).materials[0].reflection,
              (Rgb{0.9f, 0.9f, 0.9f}));
}

TEST(Mtl, NegativeColoursAndNsAreErrorsAtTheirPosition) {
    EXPECT_NE(mtl_error(obj_with_mtl("negkd", "Kd 0.5 -0.5 0.5\n"))
                  .find("negkd.mtl:2:8: Kd: -0.5 is out of range, expected a number in [0, 1e+30]"),
              std::string::npos);
    EXPECT_NE(mtl_error(obj_with_mtl("negns", "Ns -3\n")).find("negns.mtl:2:4: Ns: -3 is out of range"),
              std::string::npos);
    EXPECT_NE(mtl_error(obj_with_mtl("bigke", "Ke 1e31\n")).find("Ke: 1e+31 is out of range"), std::string::npos);
}

namespace {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr int kStrings = 100000; // the sanitized build runs ten times slower
#else
constexpr int kStrings = 1000000;
#endif

std::uint32_t float_bits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

// A number as OBJ files and other writers spell them: fixed or scientific, short or with more
// digits than a float holds, signs, -0, exponents near and beyond the fast path's range.
std::string random_number(std::mt19937& rng) {
    std::uniform_int_distribution<int> pick(0, 99);
    std::string s;
    const int sign = pick(rng);
    if (sign < 30)
        s += '-';
    else if (sign < 35)
        s += '+';
    const int digits = pick(rng) < 70 ? 1 + pick(rng) % 9 : 1 + pick(rng) % 25;
    const int point = pick(rng) < 80 ? pick(rng) % (digits + 1) : -1; // where '.' goes, -1: none
    const bool zeros = pick(rng) < 10;                                // leading zeros: 0.000123
    for (int i = 0; i < digits; ++i) {
        if (i == point) s += '.';
        s += static_cast<char>('0' + ((zeros && i < digits / 2) ? 0 : pick(rng) % 10));
    }
    if (point == digits) s += '.';
    if (pick(rng) < 25) {
        s += pick(rng) % 2 ? 'e' : 'E';
        const int es = pick(rng) % 3;
        if (es == 1) s += '-';
        if (es == 2) s += '+';
        s += std::to_string(pick(rng) < 80 ? pick(rng) % 30 : pick(rng) % 2 == 0 ? 30 + pick(rng) : 12345);
    }
    return s;
}

// Random bytes from the characters a number uses (most of them not numbers).
std::string random_garbage(std::mt19937& rng) {
    static constexpr char kChars[] = "0123456789.-+eEinfatyxX";
    std::uniform_int_distribution<int> len(1, 8), ch(0, sizeof kChars - 2);
    std::string s;
    for (int i = len(rng); i > 0; --i) s += kChars[ch(rng)];
    return s;
}
} // namespace

TEST(ObjNumbers, EightDigitsAtATimeEqualOneAtATime) {
    // read_digits against the one-digit loop: every run of 0 to 20 digits, then every byte value
    // (non-digits end the run, and bytes past 0x7F or below '0' must not carry into it), with 0
    // to 12 bytes after the run, so that both the eight-byte and the byte loop end it.
    std::mt19937 rng(7);
    for (int ndigits = 0; ndigits <= 20; ++ndigits)
        for (int stop = 0; stop < 256; ++stop)
            for (int tail = 0; tail <= 12; ++tail) {
                std::string s;
                for (int k = 0; k < ndigits; ++k) s += static_cast<char>('0' + rng() % 10);
                if (tail > 0) s += static_cast<char>(stop);
                for (int k = 1; k < tail; ++k) s += static_cast<char>(rng() % 256);
                std::uint64_t want = 5, got = 5;
                const char* q = s.data();
                while (q != s.data() + s.size() && obj::detail::is_digit(*q)) want = want * 10 + (*q++ - '0');
                const char* p = obj::detail::read_digits(s.data(), s.data() + s.size(), got);
                ASSERT_EQ(p, q) << ndigits << " digits, then byte " << stop << ", " << tail << " bytes";
                ASSERT_EQ(got, want) << ndigits << " digits, then byte " << stop << ", " << tail << " bytes";
            }
}

TEST(ObjNumbers, FastFloatParserEqualsFromChars) {
    // parse_float (the hand-written common forms, from_chars for the rest) against from_chars
    // alone: the same tokens accepted, the same float bit for bit (-0 included).
    std::mt19937 rng(12345);
    const auto same = [](const std::string& s) {
        const auto fast = obj::parse_float(s), ref = obj::parse_float_reference(s);
        if (fast.has_value() != ref.has_value()) return false;
        return !fast || float_bits(*fast) == float_bits(*ref);
    };
    int failures = 0;
    for (int i = 0; i < kStrings && failures < 10; ++i) {
        const std::string s = i % 8 == 7 ? random_garbage(rng) : random_number(rng);
        if (!same(s)) {
            ADD_FAILURE() << "'" << s << "'";
            ++failures;
        }
    }
    // Decimals next to the halfway points between neighbouring floats (where rounding first to
    // double and then to float could differ from rounding once), and the floats themselves.
    std::uniform_int_distribution<std::uint32_t> any_bits(0x00800000u, 0x7F000000u);
    for (int i = 0; i < kStrings / 4 && failures < 10; ++i) {
        std::uint32_t u = any_bits(rng);
        float f, g;
        std::memcpy(&f, &u, sizeof f);
        ++u;
        std::memcpy(&g, &u, sizeof g);
        const double mid = (static_cast<double>(f) + static_cast<double>(g)) / 2;
        char buf[64];
        for (const int precision : {9, 12, 16, 17, 18, 19}) {
            std::snprintf(buf, sizeof buf, "%.*g", precision, i % 2 ? mid : static_cast<double>(f));
            if (!same(buf)) {
                ADD_FAILURE() << "'" << buf << "'";
                ++failures;
            }
        }
    }
    for (const char* s : {"-0",
                          "0",
                          "+0",
                          "-0.0",
                          "0.",
                          ".5",
                          "-.5",
                          "5.",
                          "1e5",
                          "1E+5",
                          "1e-5",
                          "-1e-0",
                          "1e22",
                          "1e23",
                          "1e-22",
                          "1e-23",
                          "9007199254740992",
                          "9007199254740993",
                          "16777217",
                          "0.000000000000000000001",
                          "1234567890123456789",
                          "12345678901234567890",
                          "1e",
                          "1e+",
                          "-",
                          "+",
                          ".",
                          "e5",
                          "1.2.3",
                          "+-1",
                          "--1",
                          "1-",
                          "0x10",
                          "inf",
                          "-nan",
                          "1e99999"})
        EXPECT_TRUE(same(s)) << s;
    EXPECT_EQ(float_bits(*obj::parse_float("-0")), 0x80000000u);
    EXPECT_EQ(*obj::parse_float("-4.500000"), -4.5f);
}

namespace {
// A random valid OBJ: attributes and faces interleaved, every corner form, absolute and relative
// indices, polygons, materials switched back and forth, numbers in random_number's spellings,
// zero-length and repeated normals, comments, CRLF and blank lines.
std::string random_obj(std::mt19937& rng, int statements) {
    std::uniform_int_distribution<int> pick(0, 99);
    std::string s = "mtllib m.mtl\n";
    int nv = 0, nvt = 0, nvn = 0;
    const char* materials[] = {"a", "b", "c d"};
    for (int i = 0; i < statements; ++i) {
        const int what = pick(rng);
        const auto number = [&] {
            if (pick(rng) < 60) return std::to_string(pick(rng) / 10.0f - 5);
            for (;;) // a finite float (the others are errors)
                if (std::string n = random_number(rng); obj::parse_float_reference(n)) return n;
        };
        if (what < 30 || nv < 3) {
            s += "v " + number() + " " + number() + " " + number() + (pick(rng) < 10 ? " 1" : "") + "\n";
            ++nv;
        } else if (what < 45) {
            s += pick(rng) < 5 ? std::string("vn 0 0 0") : "vn " + number() + " " + number() + " " + number();
            s += pick(rng) < 10 ? "\r\n" : "\n";
            ++nvn;
        } else if (what < 55) {
            s += "vt " + number() + (pick(rng) < 80 ? " " + number() : "") + "\n";
            ++nvt;
        } else if (what < 58) {
            s += std::string("usemtl ") + materials[pick(rng) % 3] + "\n";
        } else if (what < 60) {
            s += pick(rng) < 50 ? "# a comment\n" : "\n  \t\n";
        } else {
            const int corners = pick(rng) < 85 ? 3 : 4 + pick(rng) % 4;
            const int form = pick(rng) % 4; // v, v/vt, v//vn, v/vt/vn: one form per face
            s += "f";
            for (int k = 0; k < corners; ++k) {
                const auto index = [&](int count) {
                    const int at = pick(rng) % count;
                    return std::to_string(pick(rng) < 30 ? -(count - at) : at + 1);
                };
                s += " " + index(nv);
                if (form == 1 && nvt > 0) s += "/" + index(nvt);
                if (form == 2 && nvn > 0) s += "//" + index(nvn);
                if (form == 3 && nvt > 0 && nvn > 0) s += "/" + index(nvt) + "/" + index(nvn);
            }
            s += pick(rng) < 5 ? " # face\n" : "\n";
        }
    }
    return s;
}

template <class T> bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
} // namespace

TEST(ObjFast, RandomFilesEqualTheReferenceAndBuildTheSameMeshes) {
    // The fast reader against the reference reader on random files, for several chunkings; and
    // each material group's mesh built from its indices against the mesh built from the corners'
    // values (the reference build_mesh): positions, normals, uvs and indices equal.
    std::mt19937 rng(7);
    for (int file = 0; file < 20; ++file) {
        const std::string text = random_obj(rng, 3000);
        const obj::Data ref = obj::read_reference(text, "r.obj", nullptr);
        for (std::size_t chunks : {1, 2, 5, 64}) {
            const auto fast = obj::read_fast(text, chunks);
            ASSERT_TRUE(fast.has_value()) << "file " << file << ", " << chunks << " chunks";
            EXPECT_TRUE(*fast == ref) << "file " << file << ", " << chunks << " chunks";
        }
        for (const obj::Group& g : ref.groups) {
            std::vector<IndexedCorner> with_normals;
            std::vector<MeshCorner> values;
            for (std::size_t t = 0; t + 2 < g.corners.size(); t += 3) {
                if (g.corners[t].normal < 0 || g.corners[t + 1].normal < 0 || g.corners[t + 2].normal < 0) continue;
                for (std::size_t k = t; k < t + 3; ++k) {
                    const IndexedCorner& c = g.corners[k];
                    with_normals.push_back(c);
                    values.push_back(
                        {c.position, ref.normals[static_cast<std::size_t>(c.normal)],
                         c.uv >= 0 ? std::optional(ref.uvs[static_cast<std::size_t>(c.uv)]) : std::nullopt});
                }
            }
            const Mesh by_index = build_mesh(ref.positions, ref.normals, ref.uvs, with_normals, kDefaultCreaseAngle);
            const Mesh by_value = build_mesh(ref.positions, values, kDefaultCreaseAngle);
            EXPECT_EQ(by_index.indices, by_value.indices) << "file " << file << " group " << g.material;
            // Bit for bit: a normal of overflowing numbers normalises to NaN in both.
            EXPECT_TRUE(same_bits(by_index.positions, by_value.positions));
            EXPECT_TRUE(same_bits(by_index.normals, by_value.normals));
            EXPECT_TRUE(same_bits(by_index.uvs, by_value.uvs));
        }
    }
}

TEST(ObjFast, LargeMeshBuiltInPartsEqualsTheValueBuiltMesh) {
    // Over 1.5 * 2^18 triangles the indexed build_mesh works in parts on their own threads and then
    // numbers the parts' vertices in order: the result must still be the value-built mesh, with
    // vertices shared across the parts' boundary, several normals and uvs at one position,
    // zero-length normals (the triangle's normal instead) and degenerate triangles.
    std::mt19937 rng(99);
    std::uniform_int_distribution<int> pick(0, 99);
    std::uniform_real_distribution<float> coord(-1, 1);
    std::vector<Vec3> p(20000), n(20000);
    std::vector<Vec2> uv(5000);
    for (Vec3& x : p) x = {coord(rng), coord(rng), coord(rng)};
    for (Vec3& x : n) x = pick(rng) < 2 ? Vec3{0, 0, 0} : Vec3{coord(rng), coord(rng), coord(rng)};
    for (Vec2& x : uv) x = {coord(rng), coord(rng)};
    std::vector<IndexedCorner> ic;
    for (int t = 0; t < 400000; ++t) {
        const int base = (t * 7) % 19990; // nearby positions, reused all along
        for (int k = 0; k < 3; ++k) {
            const auto at = static_cast<std::uint32_t>(pick(rng) < 3 ? base : base + pick(rng) % 10);
            const std::int32_t normal = pick(rng) < 95 ? static_cast<std::int32_t>(at) : pick(rng) * 200;
            const std::int32_t u = pick(rng) < 97 ? static_cast<std::int32_t>(at % 5000) : pick(rng);
            ic.push_back({at, u, normal});
        }
    }
    std::vector<MeshCorner> mc;
    for (const IndexedCorner& c : ic)
        mc.push_back({c.position, n[static_cast<std::size_t>(c.normal)], uv[static_cast<std::size_t>(c.uv)]});
    const Mesh by_index = build_mesh(p, n, uv, ic, kDefaultCreaseAngle);
    const Mesh by_value = build_mesh(p, mc, kDefaultCreaseAngle);
    EXPECT_EQ(by_index.indices, by_value.indices);
    EXPECT_TRUE(same_bits(by_index.positions, by_value.positions));
    EXPECT_TRUE(same_bits(by_index.normals, by_value.normals));
    EXPECT_TRUE(same_bits(by_index.uvs, by_value.uvs));
    EXPECT_TRUE(same_bits(by_index.tangents, by_value.tangents));
    EXPECT_LT(by_index.positions.size(), ic.size() / 2); // vertices were shared
}
