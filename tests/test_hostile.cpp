// Hostile input files (issue 12, "Hostile files"): each case is generated here at run time and
// must end in a clear InputError naming the file (or a warning and the visible fallback where a
// missing texture is not fatal), in bounded time and memory: CTest runs each with a TIMEOUT, and
// this process has its address space capped so a blow-up fails instead of swapping.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../src/io/json.h"
#include "shade/geometry.h"
#include "shade/io.h"

using namespace shade;
namespace fs = std::filesystem;

namespace {

// 6 GiB of address space: far above what the loaders need for these files, far below what the
// unguarded blow-ups ask for (Assimp's exponential node copies, a 16000^2 texture as floats).
const bool kCapped = [] {
    rlimit r{6ull << 30, 6ull << 30};
    return setrlimit(RLIMIT_AS, &r) == 0;
}();

// A fresh folder for one test's files.
fs::path scratch(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("shade_hostile_" + std::to_string(::getpid())) / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}
fs::path write(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
}

// The InputError a load throws; fails the test when it loads or throws anything else.
template <class F> Diagnostic error_of(F&& load) {
    try {
        load();
    } catch (const InputError& e) {
        return e.diagnostics().at(0);
    }
    ADD_FAILURE() << "expected an InputError";
    return {};
}
#define EXPECT_ERROR(load, named, text)                                                                                \
    do {                                                                                                               \
        const Diagnostic d_ = error_of([&] { load; });                                                                 \
        EXPECT_EQ(d_.file, (named).string());                                                                          \
        EXPECT_NE(d_.message.find(text), std::string::npos) << d_.message;                                             \
    } while (0)

bool has_warning(const Warnings& w, const std::string& text) {
    for (const Diagnostic& d : w)
        if (d.message.find(text) != std::string::npos) return true;
    return false;
}

// One triangle, as a COLLADA geometry "tri".
const char* kColladaHead = R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="tri"><mesh>
<source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>
<technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>
)";
const char* kColladaTail = R"(<scene><instance_visual_scene url="#s"/></scene></COLLADA>
)";

// A glTF file of one triangle mesh (its buffer beside it) and the given nodes and scene roots.
fs::path gltf_with_nodes(const fs::path& dir, const std::string& nodes, const std::string& roots) {
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    write(dir / "tri.bin", std::string(reinterpret_cast<const char*>(p), sizeof p));
    return write(dir / "graph.gltf",
                 R"({"asset": {"version": "2.0"}, "buffers": [{"uri": "tri.bin", "byteLength": 36}],
"bufferViews": [{"buffer": 0, "byteLength": 36}],
"accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}],
"meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
"nodes": [)" + nodes +
                     R"(], "scenes": [{"nodes": [)" + roots + R"(]}], "scene": 0})");
}

} // namespace

TEST(Hostile, AddressSpaceIsCapped) { EXPECT_TRUE(kCapped); }

// --- crashes inside the libraries: deep recursion ---------------------------------------------

TEST(Hostile, ColladaNodesTenThousandDeepAreAnError) {
    const fs::path d = scratch("dae_deep");
    std::string body = "<library_visual_scenes><visual_scene id=\"s\">";
    for (int i = 0; i < 10000; ++i) body += "<node>";
    body += "<instance_geometry url=\"#tri\"/>";
    for (int i = 0; i < 10000; ++i) body += "</node>";
    body += "</visual_scene></library_visual_scenes>";
    const fs::path f = write(d / "deep.dae", kColladaHead + body + kColladaTail);
    EXPECT_ERROR(load_model(f), f, "nested deeper than 512");
}

TEST(Hostile, ColladaNodeThatInstancesItselfIsAnError) {
    const fs::path d = scratch("dae_self");
    const std::string body = R"(<library_visual_scenes><visual_scene id="s">
<node id="a"><instance_geometry url="#tri"/><instance_node url="#a"/></node>
</visual_scene></library_visual_scenes>)";
    const fs::path f = write(d / "self.dae", kColladaHead + body + kColladaTail);
    const Diagnostic e = error_of([&] { load_model(f); });
    EXPECT_EQ(e.file, f.string());
    EXPECT_EQ(e.line, 10); // the node that is instanced again inside itself
    EXPECT_NE(e.message.find("instance_node cycle"), std::string::npos) << e.message;
}

TEST(Hostile, ColladaInstanceChainsDeeperThanTheLimitAreAnError) {
    // No element nesting at all: 2000 library nodes, each instancing the next.
    const fs::path d = scratch("dae_chain");
    std::string body = "<library_nodes>";
    for (int i = 0; i < 2000; ++i)
        body +=
            "<node id=\"n" + std::to_string(i) + "\"><instance_node url=\"#n" + std::to_string(i + 1) + "\"/></node>";
    body += "<node id=\"n2000\"><instance_geometry url=\"#tri\"/></node></library_nodes>";
    body +=
        R"(<library_visual_scenes><visual_scene id="s"><node><instance_node url="#n0"/></node></visual_scene></library_visual_scenes>)";
    const fs::path f = write(d / "chain.dae", kColladaHead + body + kColladaTail);
    EXPECT_ERROR(load_model(f), f, "nested deeper than 512");
}

TEST(Hostile, GltfExtrasNestedHundredThousandDeepAreAnError) {
    const fs::path d = scratch("gltf_deep");
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    const fs::path f = write(d / "deep.gltf", R"({"asset": {"version": "2.0", "extras": )" + deep + "}}");
    EXPECT_ERROR(load_model(f), f, "nested deeper than 256 levels");
    // The same JSON inside a .glb container.
    std::string json = R"({"asset": {"version": "2.0", "extras": )" + deep + "}}";
    while (json.size() % 4) json += ' ';
    std::string glb = "glTF";
    const auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(static_cast<std::uint32_t>(20 + json.size()));
    u32(static_cast<std::uint32_t>(json.size()));
    glb += "JSON" + json;
    const fs::path g = write(d / "deep.glb", glb);
    EXPECT_ERROR(load_model(g), g, "nested deeper than 256 levels");
}

TEST(Hostile, TruncatedAsciiPlyIsAnError) {
    const fs::path d = scratch("ply_truncated");
    const std::string full = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
                             "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
    const std::size_t header = full.find("end_header\n") + 11;
    EXPECT_EQ(load_model(write(d / "whole.ply", full)).meshes.at(0).indices.size(), 6u);
    // Every cut inside the body (Assimp 5.2 aborts the process on some of them).
    for (std::size_t cut = header; cut + 1 < full.size(); ++cut) {
        if (full[cut - 1] == ' ' || full[cut - 1] == '\n') continue; // a cut after a whole number...
        const fs::path f = write(d / "cut.ply", full.substr(0, cut - 1));
        const Diagnostic e = error_of([&] { load_model(f); });
        EXPECT_EQ(e.file, f.string()) << "cut at " << cut;
    }
    const fs::path f = write(d / "short.ply", full.substr(0, full.size() - 8));
    EXPECT_ERROR(load_model(f), f, "the PLY body ends in element 'face' 1 of 2");
    const fs::path g = write(d / "word.ply", full.substr(0, header) + "0 0 0\n1 x 0\n");
    EXPECT_ERROR(load_model(g), g, "expected a number, found 'x'");
}

// --- hangs --------------------------------------------------------------------------------------

TEST(Hostile, PlyDeclaringTwoToThe28ElementsEndsAtOnce) {
    const fs::path d = scratch("ply_huge");
    const std::string head = "ply\nformat binary_little_endian 1.0\nelement vertex 268435456\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 268435456\n"
                             "property list uchar int vertex_indices\nend_header\n";
    const fs::path f = write(d / "huge.ply", head + std::string(64, '\0'));
    EXPECT_ERROR(load_model(f), f, "the PLY body ends in element 'vertex'");
    const fs::path g = write(d / "huge_ascii.ply", "ply\nformat ascii 1.0\nelement vertex 268435456\nproperty float x\n"
                                                   "end_header\n1\n2\n");
    EXPECT_ERROR(load_model(g), g, "truncated");
    const fs::path h = write(d / "empty.ply", "ply\nformat ascii 1.0\nelement vertex 268435456\nend_header\n");
    EXPECT_ERROR(load_model(h), h, "element 'vertex' has no properties");
    const fs::path k =
        write(d / "over.ply", "ply\nformat ascii 1.0\nelement vertex 268435457\nproperty float x\nend_header\n");
    EXPECT_ERROR(load_model(k), k, "count up to 2^28");
}

// A Radiance HDR file: the header, then `rows` adaptive run-length scanlines of `w` pixels, every
// channel one run of the bytes of `rgbe`.
std::string hdr_file(int w, int h, const unsigned char rgbe[4]) {
    std::string s = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(h) + " +X " + std::to_string(w) + "\n";
    for (int y = 0; y < h; ++y) {
        s += {char(2), char(2), char(w >> 8), char(w & 0xFF)};
        for (int c = 0; c < 4; ++c)
            for (int left = w; left > 0;) {
                const int run = std::min(left, 127);
                s += {char(128 + run), char(rgbe[c])};
                left -= run;
            }
    }
    return s;
}

TEST(Hostile, RadianceHdrIsDecodedByTheFormulaAndTruncationIsAnError) {
    const fs::path d = scratch("hdr");
    // RGBE (128, 64, 32, 129): mantissa / 256 * 2^(129 - 128) = 1.0, 0.5, 0.25.
    const unsigned char rgbe[4] = {128, 64, 32, 129};
    const std::string full = hdr_file(300, 7, rgbe);
    const Film film = std::get<Film>(read_image(write(d / "ok.hdr", full)));
    ASSERT_EQ(film.width, 300);
    ASSERT_EQ(film.height, 7);
    for (const Rgb& p : film.pixels) {
        EXPECT_EQ(p.x, 1.0f);
        EXPECT_EQ(p.y, 0.5f);
        EXPECT_EQ(p.z, 0.25f);
    }
    // Flat (unencoded) pixels, the other form: 3 x 1 with an old-style repeat of the last one.
    const std::string flat = std::string("#?RADIANCE\n\n-Y 1 +X 4\n") + "\x80\x40\x20\x81" + "\x40\x40\x40\x80" +
                             std::string("\x01\x01\x01\x02", 4);
    const Film f2 = std::get<Film>(read_image(write(d / "flat.hdr", flat)));
    ASSERT_EQ(f2.pixels.size(), 4u);
    EXPECT_EQ(f2.pixels[0].x, 1.0f);
    for (int i = 1; i < 4; ++i) EXPECT_EQ(f2.pixels[i].x, 0.25f); // 64 / 256 * 2^0
    // Every truncation ends in an error naming the file (Debian's stb_image loops forever on some).
    const std::size_t body = full.find("+X 300\n") + 7;
    for (std::size_t cut = 0; cut < full.size(); cut += cut < body + 64 ? 1 : 37) {
        const fs::path f = write(d / "cut.hdr", full.substr(0, cut));
        const Diagnostic e = error_of([&] { load_environment_image(f); });
        EXPECT_EQ(e.file, f.string()) << "cut at " << cut;
    }
    // A header that declares the largest image over 4 bytes of data: refused before allocating.
    const fs::path big = write(d / "big.hdr", "#?RADIANCE\n\n-Y 16384 +X 32768\n\x02\x02\x80\x00");
    EXPECT_ERROR(load_environment_image(big), big, "truncated");
}

TEST(Hostile, SpecialFilesAreNeverOpened) {
    const fs::path d = scratch("special");
    ASSERT_EQ(::mkfifo((d / "fifo.obj").c_str(), 0600), 0);
    for (const char* name : {"fifo.gltf", "fifo.glb", "fifo.dae", "fifo.ply", "fifo.hdr", "fifo.exr", "fifo.png",
                             "fifo.json", "fifo.bin", "fifo.mtl", "fifo.pfm"})
        ASSERT_EQ(::mkfifo((d / name).c_str(), 0600), 0);
    fs::create_directories(d / "dir.obj");
    for (const char* name : {"fifo.obj", "fifo.gltf", "fifo.glb", "fifo.dae", "fifo.ply"})
        EXPECT_ERROR(load_model(d / name), d / name, "is a FIFO, expected a regular file");
    EXPECT_ERROR(load_model(d / "dir.obj"), d / "dir.obj", "is a directory");
    EXPECT_ERROR(load_model("/dev/zero.obj"), fs::path("/dev/zero.obj"), "cannot open file");
    EXPECT_ERROR(load_environment_image(d / "fifo.hdr"), d / "fifo.hdr", "FIFO");
    EXPECT_ERROR(load_environment_image(d / "fifo.exr"), d / "fifo.exr", "FIFO");
    EXPECT_ERROR(read_image(d / "fifo.png"), d / "fifo.png", "FIFO");
    EXPECT_ERROR(read_image(d / "fifo.pfm"), d / "fifo.pfm", "FIFO");
    EXPECT_ERROR(read_file_bytes("/dev/zero"), fs::path("/dev/zero"), "is a device");
    RenderOptions o;
    EXPECT_ERROR(load_scene(d / "fifo.json", o), d / "fifo.json", "FIFO");
    // A texture that is a FIFO or a device: a warning and the fallback.
    Warnings w;
    EXPECT_EQ(load_texture(d / "fifo.png", true, Wrap::repeat, Wrap::repeat, &w), fallback_texture());
    EXPECT_EQ(load_texture("/dev/zero", true, Wrap::repeat, Wrap::repeat, &w), fallback_texture());
    ASSERT_EQ(w.size(), 2u);
    EXPECT_NE(w[0].message.find("FIFO"), std::string::npos) << w[0].message;
    EXPECT_NE(w[1].message.find("device"), std::string::npos) << w[1].message;
    // A glTF buffer that is a FIFO is an error naming it; an MTL that is one, a warning.
    const fs::path g =
        write(d / "buf.gltf", R"({"asset": {"version": "2.0"}, "buffers": [{"uri": "fifo.bin", "byteLength": 36}]})");
    EXPECT_ERROR(load_model(g), d / "fifo.bin", "FIFO");
    Warnings mw;
    const Model m = load_model(write(d / "m.obj", "mtllib fifo.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                               kDefaultCreaseAngle, &mw);
    EXPECT_EQ(m.meshes.size(), 1u);
    EXPECT_TRUE(has_warning(mw, "FIFO")) << (mw.empty() ? "" : mw[0].message);
}

TEST(Hostile, JsonObjectOfManyKeysIsReadInLinearTime) {
    // 200,000 distinct keys, then one repeated: a scan of the keys before each new one is 2e10
    // comparisons (minutes); a hash set, well under a second.
    std::string text = "{";
    for (int i = 0; i < 200000; ++i) text += "\"k" + std::to_string(i) + "\": 0, ";
    const auto t0 = std::chrono::steady_clock::now();
    const json::Value v = json::parse(text + "\"end\": 1}", "keys.json");
    EXPECT_EQ(v.members.size(), 200001u);
    try {
        json::parse(text + "\"k123\": 1}", "dup.json");
        ADD_FAILURE() << "a duplicate key must be an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("duplicate field 'k123'"), std::string::npos) << e.what();
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
}

TEST(Hostile, NormalsAroundAVertexOf200000TrianglesAreLinearAndRight) {
    // A cone of 200,000 triangles around its apex (half-angle alpha from the axis to a face
    // normal). By symmetry the generated apex normal, for the face at azimuth phi0, sums the face
    // normals within the crease angle c of it: the faces with |phi - phi0| < delta where
    // cos c = cos^2 alpha + sin^2 alpha cos delta, all with the same corner angle. The sum is
    // (sin alpha sin(delta)/delta cos phi0, cos alpha, sin alpha sin(delta)/delta sin phi0).
    const int n = 200000;
    for (const float alpha : {radians(20.0f), radians(50.0f)}) {
        std::vector<Vec3> positions{{0, 0, 0}};
        const float slope = std::tan(alpha); // rim height below the apex per unit radius
        for (int i = 0; i < n; ++i) {
            const float phi = 2 * kPi * static_cast<float>(i) / n;
            positions.push_back({std::cos(phi), -slope, std::sin(phi)});
        }
        std::vector<MeshCorner> corners;
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = 1 + i, b = 1 + (i + 1) % n;
            corners.push_back({0, {}, {}});
            corners.push_back({b, {}, {}});
            corners.push_back({a, {}, {}});
        }
        const float crease = radians(60.0f);
        const auto t0 = std::chrono::steady_clock::now();
        const Mesh m = build_mesh(positions, corners, crease);
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
        ASSERT_EQ(m.indices.size(), 3u * n);
        const double ca = std::cos(alpha), sa = std::sin(alpha);
        const double cos_delta = std::clamp((std::cos(crease) - ca * ca) / (sa * sa), -1.0, 1.0);
        const double delta = std::acos(cos_delta);
        const double radial = sa * std::sin(delta) / delta;
        double worst = 0;
        for (int f = 0; f < n; f += 997) {
            const double phi0 = 2 * kPi * (f + 0.5) / n;
            const Vec3 expect =
                normalize(Vec3{float(radial * std::cos(phi0)), float(ca), float(radial * std::sin(phi0))});
            const Vec3 got = m.normals[m.indices[3 * f]]; // the apex corner of face f
            worst = std::max(worst, double(std::acos(std::clamp(dot(got, expect), -1.0f, 1.0f))));
        }
        // At such a vertex the faces are grouped by normal in cells of about 6 degrees and the
        // crease test takes or leaves a whole cell: where every face is within the crease angle
        // (alpha 20) the sum is exact; where the window has edges (alpha 50, delta = 81.5
        // degrees) they move by up to a cell, which tilts the normal by 2.9 degrees measured.
        EXPECT_LT(worst, radians(alpha < radians(30.0f) ? 0.01f : 4.0f)) << "alpha " << alpha;
    }
}

// --- memory -------------------------------------------------------------------------------------

TEST(Hostile, ExponentialInstancingIsRefusedWithItsSize) {
    // COLLADA: 40 library nodes, each instancing the next twice: 2^40 placed triangles.
    const fs::path d = scratch("instancing");
    std::string body = "<library_nodes>";
    for (int i = 0; i < 40; ++i) {
        const std::string next = "#n" + std::to_string(i + 1);
        body += "<node id=\"n" + std::to_string(i) + "\"><instance_node url=\"" + next + "\"/><instance_node url=\"" +
                next + "\"/></node>";
    }
    body += "<node id=\"n40\"><instance_geometry url=\"#tri\"/></node></library_nodes>";
    body +=
        R"(<library_visual_scenes><visual_scene id="s"><node><instance_node url="#n0"/></node></visual_scene></library_visual_scenes>)";
    const fs::path f = write(d / "exp.dae", kColladaHead + body + kColladaTail);
    EXPECT_ERROR(load_model(f), f, "the node graph expands to ");
    // glTF: node i has node i + 1 twice as its child.
    std::string nodes;
    for (int i = 0; i < 40; ++i)
        nodes += "{\"children\": [" + std::to_string(i + 1) + ", " + std::to_string(i + 1) + "]},";
    nodes += "{\"mesh\": 0}";
    const fs::path g = gltf_with_nodes(d, nodes, "0");
    EXPECT_ERROR(load_model(g), g, "more than 1048576 mesh instances");
    // Doubling levels of nodes without meshes: 2^40 visits of nothing, refused too.
    std::string empty;
    for (int i = 0; i < 40; ++i)
        empty += "{\"children\": [" + std::to_string(i + 1) + ", " + std::to_string(i + 1) + "]},";
    empty += "{}, {\"mesh\": 0}"; // node 40 is empty; node 41 gives the file a mesh
    const fs::path h = gltf_with_nodes(d, empty, "0, 41");
    EXPECT_ERROR(load_model(h), h, "more than 4194304 node instances");
    // A few doublings are fine: 2^6 triangles.
    std::string few;
    for (int i = 0; i < 6; ++i)
        few += "{\"children\": [" + std::to_string(i + 1) + ", " + std::to_string(i + 1) + "]},";
    few += "{\"mesh\": 0}";
    EXPECT_EQ(load_model(gltf_with_nodes(d, few, "0")).objects.size(), 64u);
}

std::string png_header(std::uint32_t w, std::uint32_t h) {
    std::string s = "\x89PNG\r\n\x1a\n";
    const auto be = [&](std::uint32_t v) {
        for (int k = 3; k >= 0; --k) s += char((v >> (8 * k)) & 0xFF);
    };
    be(13);
    s += "IHDR";
    be(w);
    be(h);
    s += {char(8), char(6), char(0), char(0), char(0)};
    be(0); // CRC (stb_image does not check it)
    return s;
}

TEST(Hostile, HugeTexturesAreRefusedOrDownsampled) {
    // A 50-byte file declaring 16000 x 16000: 4 GiB as float texels. A warning and the fallback.
    const std::string small = png_header(16000, 16000);
    Warnings w;
    EXPECT_EQ(decode_texture(reinterpret_cast<const unsigned char*>(small.data()), small.size(), "huge.png", true,
                             Wrap::repeat, Wrap::repeat, &w),
              fallback_texture());
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].message.find("16000 x 16000 is too large"), std::string::npos) << w[0].message;
    // 8192 x 2050 (just over 2^24 texels) of alternating black and white columns, as an
    // uncompressed BMP: downsampled by 2 to 4096 x 1025, each texel the mean 0.5 exactly.
    const int bw = 8192, bh = 2050;
    const std::size_t row = bw * 3;
    std::string bmp = "BM";
    const auto le = [&](std::uint32_t v, int n) {
        for (int k = 0; k < n; ++k) bmp += char((v >> (8 * k)) & 0xFF);
    };
    le(static_cast<std::uint32_t>(54 + row * bh), 4);
    le(0, 4);
    le(54, 4);
    le(40, 4);
    le(bw, 4);
    le(bh, 4);
    le(1, 2);
    le(24, 2);
    le(0, 4);
    le(static_cast<std::uint32_t>(row * bh), 4);
    le(2835, 4);
    le(2835, 4);
    le(0, 4);
    le(0, 4);
    std::string line(row, '\0');
    for (int x = 0; x < bw; x += 2) line[3 * x] = line[3 * x + 1] = line[3 * x + 2] = char(255);
    for (int y = 0; y < bh; ++y) bmp += line;
    Warnings w2;
    const auto t = decode_texture(reinterpret_cast<const unsigned char*>(bmp.data()), bmp.size(), "big.bmp", false,
                                  Wrap::repeat, Wrap::repeat, &w2);
    ASSERT_EQ(w2.size(), 1u);
    EXPECT_NE(w2[0].message.find("downsampled to 4096 x 1025"), std::string::npos) << w2[0].message;
    ASSERT_EQ(t->levels.at(0).width, 4096);
    ASSERT_EQ(t->levels.at(0).height, 1025);
    for (const Vec4f& v : t->levels[0].texels) {
        ASSERT_EQ(v.r, 0.5f);
        ASSERT_EQ(v.a, 1.0f);
    }
}

TEST(Hostile, TessellationHasATotalLimit) {
    // Five spheres of 4096 segments: 5 x 2 x 4096 x 2048 = 84 million triangles, refused before
    // any is made (one is exactly the limit of 2^24).
    std::string objects;
    for (int i = 0; i < 5; ++i) objects += std::string(i ? "," : "") + R"({"shape": "sphere", "segments": 4096})";
    const std::string scene =
        R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "objects": [)" + objects + "]}";
    RenderOptions o;
    const auto t0 = std::chrono::steady_clock::now();
    const Diagnostic e = error_of([&] { parse_scene(scene, "many.json", ".", o); });
    EXPECT_EQ(e.file, "many.json");
    EXPECT_NE(e.message.find("83886080 triangles"), std::string::npos) << e.message;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
    const Diagnostic t = error_of([&] {
        parse_scene(R"({"objects": [{"shape": "teapot", "subdivisions": 512}, {"shape": "box"}]})", "teapots.json", ".",
                    o);
    });
    // 32 patches x 2 x 512^2 + 12: just over the limit of 2^24 = 16777216.
    EXPECT_NE(t.message.find("16777228 triangles in all"), std::string::npos) << t.message;
    EXPECT_NE(t.message.find("limit of 16777216"), std::string::npos) << t.message;
    const Diagnostic c = error_of([&] { // 2 x 4096^2 squares' triangles + 12
        parse_scene(R"({"objects": [{"shape": "plane", "checker": {"squares": 4096}}, {"shape": "box"}]})", "c.json",
                    ".", o);
    });
    EXPECT_NE(c.message.find("33554444 triangles in all"), std::string::npos) << c.message;
}

// --- missing and misplaced files referenced by models (warnings, never fatal) -------------------

std::string bmp_2x2() { // 2 x 2 white, uncompressed 24-bit
    std::string s = "BM";
    const auto le = [&](std::uint32_t v, int n) {
        for (int k = 0; k < n; ++k) s += char((v >> (8 * k)) & 0xFF);
    };
    le(54 + 16, 4), le(0, 4), le(54, 4), le(40, 4), le(2, 4), le(2, 4), le(1, 2), le(24, 2), le(0, 4), le(16, 4);
    le(2835, 4), le(2835, 4), le(0, 4), le(0, 4);
    for (int y = 0; y < 2; ++y) s += std::string(6, char(255)) + std::string(2, '\0');
    return s;
}
const char* kTriObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";

TEST(ModelReferences, MissingOrOutsideTexturesAndLibrariesAreWarnings) {
    const fs::path d = scratch("refs");
    fs::create_directories(d / "model");
    write(d / "outside.png", bmp_2x2());
    write(d / "outside.mtl", "newmtl m\nKd 1 0 0\n");
    write(d / "model" / "wood.png", bmp_2x2());
    write(d / "model" / "a.mtl", "newmtl m\nKd 1 1 1\nmap_Kd C:\\Users\\artist\\textures\\wood.png\n"
                                 "newmtl out\nmap_Kd ../outside.png\nnewmtl gone\nmap_Kd nowhere.png\n");
    const fs::path obj = write(d / "model" / "m.obj",
                               std::string("mtllib a.mtl\nmtllib missing.mtl\nmtllib ../outside.mtl\n") + kTriObj +
                                   "usemtl m\nf 1/1 2/2 3/3\nusemtl out\nf 1/1 2/2 3/3\n"
                                   "usemtl gone\nf 1/1 2/2 3/3\n");
    Warnings w;
    const Model m = load_model(obj, kDefaultCreaseAngle, &w);
    ASSERT_EQ(m.materials.size(), 4u); // the default group, m, out, gone
    const auto texture_of = [&](const std::string& name) {
        for (const Material& mat : m.materials)
            if (mat.name == name) return mat.color_map.texture;
        return std::shared_ptr<const Texture>();
    };
    // The Windows path's base name, found beside the model: the real (white) texture.
    ASSERT_TRUE(texture_of("m"));
    EXPECT_NE(texture_of("m"), fallback_texture());
    EXPECT_EQ(texture_of("m")->levels[0].texels[0].r, 1.0f);
    EXPECT_TRUE(has_warning(w, "using 'wood.png' from the model's folder"));
    EXPECT_EQ(texture_of("out"), fallback_texture());
    EXPECT_TRUE(has_warning(w, "'../outside.png' lies outside the model's folder (pass --allow-outside-paths"));
    EXPECT_EQ(texture_of("gone"), fallback_texture());
    EXPECT_TRUE(has_warning(w, "'nowhere.png' not found"));
    EXPECT_TRUE(has_warning(w, "material library 'missing.mtl' not found; using the default material"));
    EXPECT_TRUE(has_warning(w, "material library '../outside.mtl' lies outside the model's folder"));
    // With --allow-outside-paths the outside files are read.
    const Model all = load_model(obj, kDefaultCreaseAngle, nullptr, true);
    for (const Material& mat : all.materials)
        if (mat.name == "out") EXPECT_NE(mat.color_map.texture, fallback_texture());
}

TEST(ModelReferences, ABareFileNameInTheWorkingFolderLoadsWithItsTexture) {
    const fs::path d = scratch("bare");
    write(d / "t.png", bmp_2x2());
    write(d / "a.mtl", "newmtl m\nmap_Kd t.png\nnewmtl gone\nmap_Kd gone.png\n");
    write(d / "model.obj",
          std::string("mtllib a.mtl\nmtllib nope.mtl\nusemtl m\n") + kTriObj + "usemtl gone\nf 1/1 2/2 3/3\n");
    const fs::path cwd = fs::current_path();
    fs::current_path(d);
    Warnings w;
    Model m;
    EXPECT_NO_THROW(m = load_model("model.obj", kDefaultCreaseAngle, &w));
    fs::current_path(cwd);
    ASSERT_EQ(m.materials.size(), 2u); // m, gone
    EXPECT_TRUE(m.materials[0].color_map.texture);
    EXPECT_NE(m.materials[0].color_map.texture, fallback_texture());
    EXPECT_EQ(m.materials[1].color_map.texture, fallback_texture());
    // Missing files beside a bare name are "not found", not "outside the folder".
    ASSERT_EQ(w.size(), 2u);
    EXPECT_NE(w[0].message.find("'nope.mtl' not found"), std::string::npos) << w[0].message;
    EXPECT_NE(w[1].message.find("'gone.png' not found"), std::string::npos) << w[1].message;
}

TEST(ModelReferences, ColladaTextureUnderAWindowsPathIsFoundBesideTheModel) {
    const fs::path d = scratch("dae_tex");
    write(d / "wood.png", bmp_2x2());
    const std::string body =
        R"(<library_images><image id="img"><init_from>C:\Documents and Settings\me\wood.png</init_from></image></library_images>
<library_effects><effect id="fx"><profile_COMMON>
<newparam sid="surf"><surface type="2D"><init_from>img</init_from></surface></newparam>
<newparam sid="samp"><sampler2D><source>surf</source></sampler2D></newparam>
<technique sid="t"><lambert><diffuse><texture texture="samp" texcoord="uv"/></diffuse></lambert></technique>
</profile_COMMON></effect></library_effects>
<library_materials><material id="mat"><instance_effect url="#fx"/></material></library_materials>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#tri"><bind_material><technique_common>
<instance_material symbol="m" target="#mat"/></technique_common></bind_material></instance_geometry></node></visual_scene></library_visual_scenes>
)";
    std::string head = kColladaHead;
    head.replace(head.find("<triangles count"), 10, "<triangles material=\"m\"");
    Warnings w;
    const Model m = load_model(write(d / "t.dae", head + body + kColladaTail), kDefaultCreaseAngle, &w);
    bool textured = false;
    for (const Material& mat : m.materials)
        textured |= mat.color_map.texture && mat.color_map.texture != fallback_texture();
    EXPECT_TRUE(textured);
    EXPECT_TRUE(has_warning(w, "using 'wood.png' from the model's folder"));
}

// --- a model of lights only ---------------------------------------------------------------------

TEST(LightRig, AModelOfOnlyLightsBringsItsLightsIntoAScene) {
    const fs::path d = scratch("rig");
    write(d / "rig.gltf", R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_lights_punctual"],
"extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 683, "color": [1, 0.5, 0.25]},
                                                  {"type": "directional", "intensity": 683}]}},
"nodes": [{"translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
          {"extensions": {"KHR_lights_punctual": {"light": 1}}}],
"scenes": [{"nodes": [0, 1]}]})");
    const Model rig = load_model(d / "rig.gltf");
    EXPECT_TRUE(rig.objects.empty());
    ASSERT_EQ(rig.lights.size(), 2u);
    RenderOptions o;
    const Scene s = parse_scene(R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
        "objects": [{"shape": "sphere"}, {"mesh": "rig.gltf", "transform": {"translate": [1, 0, 0]}}]})",
                                "scene.json", d, o);
    ASSERT_EQ(s.lights.size(), 2u);
    const auto* point = std::get_if<PointLight>(&s.lights[0]);
    ASSERT_TRUE(point);
    EXPECT_NEAR(point->position.x, 1.0f, 1e-6f); // placed by the object's transform
    EXPECT_NEAR(point->position.y, 3.0f, 1e-6f);
    EXPECT_NEAR(point->color.diffuse.y, 0.5f, 1e-6f); // 683 cd / 683 x colour
    // Rendered on its own it has nothing to show: an error that says what to do.
    EXPECT_ERROR(load_scene(d / "rig.gltf", o), d / "rig.gltf", "holds only lights; place it in a scene file");
    // A file with neither meshes nor lights is still an error.
    const fs::path empty = write(d / "empty.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}]})");
    EXPECT_ERROR(load_model(empty), empty, "no triangle meshes and no lights");
}

TEST(LightRig, AColladaLightRigLoads) {
    const fs::path d = scratch("rig_dae");
    const fs::path f = write(d / "rig.dae", R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_lights><light id="sun"><technique_common><directional><color>1 1 1</color></directional></technique_common></light>
<light id="lamp"><technique_common><point><color>0.5 0.5 0.5</color><constant_attenuation>1</constant_attenuation></point></technique_common></light></library_lights>
<library_visual_scenes><visual_scene id="s"><node id="n1" name="n1"><instance_light url="#sun"/></node>
<node id="n2" name="n2"><translate>0 2 0</translate><instance_light url="#lamp"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene></COLLADA>
)");
    const Model rig = load_model(f);
    EXPECT_TRUE(rig.objects.empty());
    EXPECT_EQ(rig.lights.size(), 2u);
}
