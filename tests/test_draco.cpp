// KHR_draco_mesh_compression: a mesh encoded with the Draco library (independently of the
// loader's decoding path), packed into a .glb with the extension, loads as the same geometry as
// its uncompressed glTF twin.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>

#include "shade/io.h"

using namespace shade;
namespace fs = std::filesystem;

namespace {
void write_glb(const fs::path& p, const std::string& json_text, const std::string& bin) {
    std::string j = json_text, b = bin;
    while (j.size() % 4) j += ' ';
    while (b.size() % 4) b += '\0';
    const auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string out = "glTF" + u32(2) + u32(static_cast<std::uint32_t>(12 + 8 + j.size() + 8 + b.size()));
    out += u32(static_cast<std::uint32_t>(j.size())) + "JSON" + j;
    out += u32(static_cast<std::uint32_t>(b.size())) + std::string("BIN\0", 4) + b;
    std::ofstream(p, std::ios::binary) << out;
}
using Tri = std::array<float, 9>;
std::vector<Tri> triangles(const Model& m) {
    std::vector<Tri> out;
    for (const Object& o : m.objects) {
        const Mesh& mesh = m.meshes[o.mesh];
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            std::array<Vec3, 3> v;
            for (int k = 0; k < 3; ++k) v[k] = mesh.positions[mesh.indices[3 * t + k]];
            // Start at the smallest corner: rotation of a triangle does not change it.
            auto key = [](Vec3 a) { return std::array<float, 3>{a.x, a.y, a.z}; };
            int first = 0;
            for (int k = 1; k < 3; ++k)
                if (key(v[k]) < key(v[first])) first = k;
            Tri tri;
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c) tri[3 * k + c] = v[(first + k) % 3][c];
            out.push_back(tri);
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}
} // namespace

TEST(Draco, CompressedAndUncompressedGiveTheSameGeometry) {
    const Mesh src = make_teapot(3);
    const int faces = static_cast<int>(src.triangle_count());
    // Encode with Draco, without quantisation (lossless positions).
    draco::TriangleSoupMeshBuilder builder;
    builder.Start(faces);
    const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    for (int f = 0; f < faces; ++f)
        builder.SetAttributeValuesForFace(pos, draco::FaceIndex(f), &src.positions[src.indices[3 * f]],
                                          &src.positions[src.indices[3 * f + 1]], &src.positions[src.indices[3 * f + 2]]);
    std::unique_ptr<draco::Mesh> dm = builder.Finalize();
    ASSERT_TRUE(dm);
    draco::Encoder encoder;
    encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
    draco::EncoderBuffer buffer;
    ASSERT_TRUE(encoder.EncodeMeshToBuffer(*dm, &buffer).ok());
    const std::string bin(buffer.data(), buffer.size());
    const int draco_pos = dm->GetNamedAttributeId(draco::GeometryAttribute::POSITION);

    const fs::path d = fs::temp_directory_path() / ("shade_draco_" + std::to_string(::getpid()));
    fs::create_directories(d);
    const std::string json =
        R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
            "extensionsRequired": ["KHR_draco_mesh_compression"],
            "buffers": [{"byteLength": )" + std::to_string(bin.size()) + R"(}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": )" + std::to_string(bin.size()) + R"(}],
            "accessors": [{"componentType": 5126, "count": )" + std::to_string(dm->num_points()) + R"(, "type": "VEC3"},
                          {"componentType": 5125, "count": )" + std::to_string(3 * dm->num_faces()) + R"(, "type": "SCALAR"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1,
                "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": )" +
        std::to_string(draco_pos) + R"(}}}}]}],
            "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
    write_glb(d / "draco.glb", json, bin);

    // The uncompressed twin: the same triangles, positions and indices in a plain buffer.
    std::string plain;
    for (const Vec3& p : src.positions) plain.append(reinterpret_cast<const char*>(&p), sizeof p);
    const std::size_t index_offset = plain.size();
    plain.append(reinterpret_cast<const char*>(src.indices.data()), src.indices.size() * 4);
    const std::string json2 =
        R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": )" + std::to_string(plain.size()) + R"(}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": )" + std::to_string(index_offset) + R"(},
                            {"buffer": 0, "byteOffset": )" + std::to_string(index_offset) + R"(, "byteLength": )" +
        std::to_string(src.indices.size() * 4) + R"(}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": )" + std::to_string(src.positions.size()) +
        R"(, "type": "VEC3"}, {"bufferView": 1, "componentType": 5125, "count": )" + std::to_string(src.indices.size()) +
        R"(, "type": "SCALAR"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
            "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
    write_glb(d / "plain.glb", json2, plain);

    const Model compressed = load_model(d / "draco.glb");
    const Model uncompressed = load_model(d / "plain.glb");
    EXPECT_EQ(compressed.meshes[0].triangle_count(), uncompressed.meshes[0].triangle_count());
    EXPECT_EQ(triangles(compressed), triangles(uncompressed));
    fs::remove_all(d);
}
