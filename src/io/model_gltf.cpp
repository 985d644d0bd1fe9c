// glTF 2.0 (.gltf with external or data-URI buffers, .glb) through tinygltf (Debian
// libtinygltf-dev), compiled here with Draco (Debian libdraco-dev) for
// KHR_draco_mesh_compression. Reads the default scene's node hierarchy, triangle primitives
// (lists, strips and fans; flat normals where the file has none, as the specification says),
// cameras, KHR_lights_punctual, and the material factors mapped to the classic model
// (docs/models.md#gltf). Every accessor is bounds-checked before it is read.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_ENABLE_DRACO
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include <cstring>
#include <limits>
#include <map>
#include <tuple>

#include "model_loaders.h"
#include "value_ranges.h"

namespace shade::detail {

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
    throw InputError(Diagnostic{path.string(), 0, 0, what});
}

// The bytes of accessor `index`: element size, stride and count, all checked against the buffer.
struct View {
    const unsigned char* data = nullptr;
    std::size_t count = 0, stride = 0, element = 0;
    int component = 0, type = 0;
};
View view_of(const tinygltf::Model& m, int index, const std::filesystem::path& path) {
    if (index < 0 || index >= static_cast<int>(m.accessors.size()))
        fail(path, "accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = m.accessors[index];
    if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size()))
        fail(path, "accessor " + std::to_string(index) + " has no buffer view (sparse accessors are not supported)");
    const tinygltf::BufferView& bv = m.bufferViews[a.bufferView];
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(m.buffers.size()))
        fail(path, "buffer view of accessor " + std::to_string(index) + " names no buffer");
    const std::vector<unsigned char>& buf = m.buffers[bv.buffer].data;
    View v;
    v.component = a.componentType;
    v.type = a.type;
    const int comp_size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    const int comps = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    if (comp_size <= 0 || comps <= 0) fail(path, "accessor " + std::to_string(index) + " has an invalid type");
    v.element = static_cast<std::size_t>(comp_size) * comps;
    v.stride = bv.byteStride ? bv.byteStride : v.element;
    v.count = a.count;
    const std::size_t start = bv.byteOffset + a.byteOffset;
    const std::size_t need = a.count == 0 ? 0 : start + v.stride * (a.count - 1) + v.element;
    if (start > buf.size() || need > buf.size() || bv.byteOffset + bv.byteLength > buf.size() || a.count > (1u << 28))
        fail(path, "accessor " + std::to_string(index) + " reaches past the end of its buffer");
    v.data = buf.data() + start;
    return v;
}

std::vector<Vec3> read_vec3(const tinygltf::Model& m, int index, const std::filesystem::path& path) {
    const View v = view_of(m, index, path);
    if (v.type != TINYGLTF_TYPE_VEC3 || v.component != TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(path,
             "accessor " + std::to_string(index) + ": expected float VEC3 (quantised attributes are not supported)");
    std::vector<Vec3> out(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
        float f[3];
        std::memcpy(f, v.data + i * v.stride, sizeof f);
        out[i] = {f[0], f[1], f[2]};
        if (!is_finite(out[i])) fail(path, "accessor " + std::to_string(index) + ": non-finite value");
    }
    return out;
}

std::vector<std::uint32_t> read_indices(const tinygltf::Model& m, int index, const std::filesystem::path& path) {
    const View v = view_of(m, index, path);
    if (v.type != TINYGLTF_TYPE_SCALAR) fail(path, "index accessor " + std::to_string(index) + " is not SCALAR");
    std::vector<std::uint32_t> out(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
        const unsigned char* p = v.data + i * v.stride;
        switch (v.component) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            out[i] = *p;
            break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t s;
            std::memcpy(&s, p, 2);
            out[i] = s;
            break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            std::memcpy(&out[i], p, 4);
            break;
        default:
            fail(path, "index accessor " + std::to_string(index) + " is not an unsigned integer type");
        }
    }
    return out;
}

std::vector<Vec2> read_uv(const tinygltf::Model& m, int index, const std::filesystem::path& path) {
    const View v = view_of(m, index, path);
    if (v.type != TINYGLTF_TYPE_VEC2) fail(path, "TEXCOORD accessor " + std::to_string(index) + " is not VEC2");
    std::vector<Vec2> out(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
        const unsigned char* p = v.data + i * v.stride;
        if (v.component == TINYGLTF_COMPONENT_TYPE_FLOAT) {
            float f[2];
            std::memcpy(f, p, sizeof f);
            out[i] = {f[0], f[1]};
        } else if (v.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) { // normalised
            out[i] = {p[0] / 255.0f, p[1] / 255.0f};
        } else if (v.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            std::uint16_t q[2];
            std::memcpy(q, p, sizeof q);
            out[i] = {q[0] / 65535.0f, q[1] / 65535.0f};
        } else {
            fail(path, "TEXCOORD accessor " + std::to_string(index) + ": unsupported component type");
        }
        if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y))
            fail(path, "TEXCOORD accessor " + std::to_string(index) + ": non-finite value");
    }
    return out;
}

Wrap to_wrap(int mode) {
    switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
        return Wrap::clamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
        return Wrap::mirror;
    default:
        return Wrap::repeat;
    }
}

Mat4 node_matrix(const tinygltf::Node& n) {
    Mat4 m;
    if (n.matrix.size() == 16) { // column-major
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m.m[r][c] = static_cast<float>(n.matrix[c * 4 + r]);
        return m;
    }
    Mat4 t, r, s;
    if (n.translation.size() == 3)
        t = translate({float(n.translation[0]), float(n.translation[1]), float(n.translation[2])});
    if (n.rotation.size() == 4) { // unit quaternion (x, y, z, w)
        const float x = float(n.rotation[0]), y = float(n.rotation[1]), z = float(n.rotation[2]),
                    w = float(n.rotation[3]);
        r.m[0] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w), 0};
        r.m[1] = {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), 0};
        r.m[2] = {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y), 0};
    }
    if (n.scale.size() == 3) s = scale({float(n.scale[0]), float(n.scale[1]), float(n.scale[2])});
    return t * r * s;
}

double number(const tinygltf::Value& obj, const char* key, double fallback) {
    return obj.IsObject() && obj.Has(key) && obj.Get(key).IsNumber() ? obj.Get(key).GetNumberAsDouble() : fallback;
}

// A texture of the model, decoded once per (image, colour or data) and wrap modes.
class TextureTable {
  public:
    TextureTable(const tinygltf::Model& g, const std::filesystem::path& path, Warnings* w)
        : m_g(g), m_path(path), m_warnings(w) {}

    TextureRef get(const tinygltf::TextureInfo& info, bool srgb) {
        return get(info.index, info.texCoord, info.extensions, srgb);
    }
    TextureRef get(const tinygltf::NormalTextureInfo& info) {
        return get(info.index, info.texCoord, info.extensions, false);
    }

  private:
    const tinygltf::Model& m_g;
    const std::filesystem::path& m_path;
    Warnings* m_warnings;
    std::map<std::tuple<int, bool>, std::shared_ptr<const Texture>> m_cache;

    TextureRef get(int index, int tex_coord, const tinygltf::ExtensionMap& ext, bool srgb) {
        TextureRef ref;
        if (index < 0 || index >= static_cast<int>(m_g.textures.size())) return ref;
        const tinygltf::Texture& t = m_g.textures[index];
        if (t.source < 0 || t.source >= static_cast<int>(m_g.images.size())) return ref;
        int coord = tex_coord;
        if (auto it = ext.find("KHR_texture_transform"); it != ext.end()) {
            const tinygltf::Value& x = it->second;
            if (x.Has("offset") && x.Get("offset").ArrayLen() == 2)
                ref.offset = {float(x.Get("offset").Get(0).GetNumberAsDouble()),
                              float(x.Get("offset").Get(1).GetNumberAsDouble())};
            if (x.Has("scale") && x.Get("scale").ArrayLen() == 2)
                ref.scale = {float(x.Get("scale").Get(0).GetNumberAsDouble()),
                             float(x.Get("scale").Get(1).GetNumberAsDouble())};
            ref.rotation = static_cast<float>(number(x, "rotation", 0));
            if (x.Has("texCoord")) coord = x.Get("texCoord").GetNumberAsInt();
        }
        if (coord != 0 && m_warnings)
            m_warnings->push_back({m_path.string(), 0, 0,
                                   "texture " + std::to_string(index) + " uses TEXCOORD_" + std::to_string(coord) +
                                       "; only TEXCOORD_0 is read, it is used instead"});
        auto& cached = m_cache[{index, srgb}];
        if (!cached) {
            const tinygltf::Image& img = m_g.images[t.source];
            Wrap wu = Wrap::repeat, wv = Wrap::repeat;
            if (t.sampler >= 0 && t.sampler < static_cast<int>(m_g.samplers.size())) {
                wu = to_wrap(m_g.samplers[t.sampler].wrapS);
                wv = to_wrap(m_g.samplers[t.sampler].wrapT);
            }
            // The image loader below keeps the encoded bytes; decode them now, as colour or data.
            cached = decode_texture(img.image.data(), img.image.size(),
                                    m_path.string() + " image " + std::to_string(t.source), srgb, wu, wv, m_warnings);
        }
        ref.texture = cached;
        return ref;
    }
};

// The value checks of docs/models.md#checked-values: each factor against the scene reader's range
// for the same quantity (value_ranges.h), so that 1e308 or a negative colour is an error here.
void check_value(const std::filesystem::path& path, const std::string& what, double v, ValueRange r) {
    if (!r.contains(v)) fail(path, out_of_range(what, v, r));
}
void check_values(const std::filesystem::path& path, const std::string& what, const std::vector<double>& v,
                  ValueRange r) {
    for (std::size_t i = 0; i < v.size(); ++i) check_value(path, what + "[" + std::to_string(i) + "]", v[i], r);
}
void check_material_values(const tinygltf::Material& g, const std::filesystem::path& path) {
    const std::string what = "material '" + g.name + "'";
    check_values(path, what + ".baseColorFactor", g.pbrMetallicRoughness.baseColorFactor, kColorRange);
    check_value(path, what + ".metallicFactor", g.pbrMetallicRoughness.metallicFactor, kUnitRange);
    check_value(path, what + ".roughnessFactor", g.pbrMetallicRoughness.roughnessFactor, kUnitRange);
    check_values(path, what + ".emissiveFactor", g.emissiveFactor, kColorRange);
    if (auto it = g.extensions.find("KHR_materials_emissive_strength"); it != g.extensions.end())
        check_value(path, what + ".emissiveStrength", number(it->second, "emissiveStrength", 1), kIntensityRange);
    if (auto it = g.extensions.find("KHR_materials_ior"); it != g.extensions.end())
        check_value(path, what + ".ior", number(it->second, "ior", 1.5), kIorRange);
}

// glTF metallic-roughness factors and textures as shade's pbr material (docs/models.md#gltf).
Material to_material(const tinygltf::Material& g, TextureTable& tex) {
    Material m;
    m.name = g.name.empty() ? "material" : g.name;
    const auto& pbr = g.pbrMetallicRoughness;
    const Rgb base = pbr.baseColorFactor.size() >= 3 ? Rgb{float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                                                           float(pbr.baseColorFactor[2])}
                                                     : Rgb{1, 1, 1};
    const float metal = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
    const float rough = std::clamp(float(pbr.roughnessFactor), 0.02f, 1.0f);
    m.model = ReflectionModel::pbr;
    m.base_color = base;
    m.metallic = metal;
    m.roughness = rough;
    m.ambient = base * (1 - metal); // the ambient term reflects the diffuse albedo
    m.color_map = tex.get(pbr.baseColorTexture, true);
    m.metallic_roughness_map = tex.get(pbr.metallicRoughnessTexture, false);
    m.emission_map = tex.get(g.emissiveTexture, true);
    m.normal_map = tex.get(g.normalTexture);
    m.normal_scale = static_cast<float>(g.normalTexture.scale);
    m.opacity = pbr.baseColorFactor.size() == 4 ? static_cast<float>(pbr.baseColorFactor[3]) : 1.0f;
    if (g.alphaMode == "MASK") {
        m.alpha_mask = true;
        m.alpha_cutoff = static_cast<float>(g.alphaCutoff);
    }
    if (g.emissiveFactor.size() == 3)
        m.emission = {float(g.emissiveFactor[0]), float(g.emissiveFactor[1]), float(g.emissiveFactor[2])};
    if (auto it = g.extensions.find("KHR_materials_emissive_strength"); it != g.extensions.end())
        m.emission *= static_cast<float>(number(it->second, "emissiveStrength", 1));
    // A double-sided glTF material is one surface seen from both sides, so it also emits from both.
    m.two_sided_emission = g.doubleSided && max_component(m.emission) > 0;
    if (auto it = g.extensions.find("KHR_materials_ior"); it != g.extensions.end())
        m.ior = static_cast<float>(number(it->second, "ior", 1.5));
    if (auto it = g.extensions.find("KHR_materials_specular"); it != g.extensions.end())
        m.specular_weight = static_cast<float>(number(it->second, "specularFactor", 1));
    if (auto it = g.extensions.find("KHR_materials_transmission"); it != g.extensions.end()) {
        const float t = static_cast<float>(number(it->second, "transmissionFactor", 0));
        m.transmission = Rgb{1, 1, 1} * (t * (1 - metal));
        m.reflection = {1, 1, 1};
        m.fresnel = FresnelMode::dielectric;
        m.ambient = m.ambient * (1 - t); // the transmitted part is traced
    }
    return m;
}

// tinygltf parses JSON recursively (nlohmann-json, then its own walk of `extras`): a document
// nested 100,000 deep overflows the stack. Count the nesting first; strings are skipped.
void check_json_depth(std::string_view json, const std::filesystem::path& path) {
    constexpr int kMaxDepth = 256;
    int depth = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < json.size(); ++i) {
        const char c = json[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxDepth)
                fail(path, "the JSON is nested deeper than " + std::to_string(kMaxDepth) + " levels");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

// The JSON chunk of a .glb (glTF 2.0 spec, 4.4: a 12-byte header, then chunks of length, type, data).
std::string_view glb_json(std::string_view glb, const std::filesystem::path& path) {
    if (glb.size() < 20) fail(path, "not a glTF binary file: shorter than its header");
    std::uint32_t length = 0;
    std::memcpy(&length, glb.data() + 12, 4);
    if (glb.substr(16, 4) != "JSON" || length > glb.size() - 20)
        fail(path, "not a glTF binary file: the first chunk is not JSON within the file");
    return glb.substr(20, length);
}

} // namespace

Model load_gltf(const std::filesystem::path& path, Warnings* warnings, bool allow_outside_paths) {
    tinygltf::TinyGLTF loader;
    // Every name "exists": the read below resolves it (find_reference: inside the folder, or by
    // its base name there) and reads only regular files; tinygltf would also look in the
    // working directory.
    struct Policy {
        std::filesystem::path base;
        bool allow;
        std::string file;
        std::optional<Diagnostic> refused;
        Warnings* warnings;
    } policy{path.parent_path(), allow_outside_paths, path.string(), {}, warnings};
    tinygltf::FsCallbacks fs{
        [](const std::string&, void*) { return true; }, &tinygltf::ExpandFilePath,
        [](std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
            auto* p = static_cast<Policy*>(user);
            std::string rel = std::filesystem::path(file).lexically_relative(p->base).string();
            if (rel.empty() || p->base.empty()) rel = file;
            std::string note;
            const auto found = find_reference(p->base, rel, p->allow, p->file, &note);
            try {
                if (!found) throw InputError(Diagnostic{p->file, 0, 0, note});
                if (!note.empty() && p->warnings) p->warnings->push_back({p->file, 0, 0, note});
                const std::string bytes = read_file_bytes(*found);
                out->assign(bytes.begin(), bytes.end());
                return true;
            } catch (const InputError& e) {
                p->refused = e.diagnostics()[0];
                if (err) *err += p->refused->file + ": " + p->refused->message;
                return false;
            }
        },
        &tinygltf::WriteWholeFile, &policy};
    loader.SetFsCallbacks(fs);
    // Keep every image's encoded bytes; a material that uses one decodes it as colour (sRGB) or data.
    // tinygltf hands an image in a buffer view over without checking the view against its
    // buffer (found by fuzzing): check it here, on the model being filled (its buffers and views
    // are read before the images).
    tinygltf::Model g;
    loader.SetImageLoader(
        [](tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
           const unsigned char* bytes, int size, void* user) {
            const auto* m = static_cast<const tinygltf::Model*>(user);
            if (image->bufferView >= 0) {
                const tinygltf::BufferView& bv = m->bufferViews.at(static_cast<std::size_t>(image->bufferView));
                const std::size_t have = m->buffers.at(static_cast<std::size_t>(bv.buffer)).data.size();
                if (bv.byteOffset > have || bv.byteLength > have - bv.byteOffset || size < 0) {
                    if (err)
                        *err +=
                            "image " + std::to_string(index) + ": its buffer view reaches past the end of its buffer";
                    return false;
                }
            }
            image->image.assign(bytes, bytes + std::max(size, 0));
            return true;
        },
        &g);
    std::string err, warn;
    const std::string ext = lower_extension(path);
    const std::string bytes = read_file_bytes(path);
    check_json_depth(ext == ".glb" ? glb_json(bytes, path) : std::string_view(bytes), path);
    if (bytes.size() > std::numeric_limits<unsigned int>::max()) fail(path, "the file is too large for glTF");
    const std::string base = path.parent_path().string();
    const bool ok =
        ext == ".glb"
            ? loader.LoadBinaryFromMemory(&g, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                          static_cast<unsigned int>(bytes.size()), base)
            : loader.LoadASCIIFromString(&g, &err, &warn, bytes.data(), static_cast<unsigned int>(bytes.size()), base);
    if (!ok && policy.refused) throw InputError(*policy.refused);
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        fail(path, "not a readable glTF file: " + (err.empty() ? std::string("unknown error") : err));
    }
    if (!warn.empty() && warnings) warnings->push_back({path.string(), 0, 0, "glTF: " + warn});

    Model model;
    TextureTable textures(g, path, warnings);
    for (const tinygltf::Material& mat : g.materials) {
        check_material_values(mat, path);
        model.materials.push_back(to_material(mat, textures));
    }
    for (const tinygltf::Light& l : g.lights) {
        const std::string what = "light '" + l.name + "'";
        check_values(path, what + ".color", l.color, kColorRange);
        check_value(path, what + ".intensity", l.intensity, kIntensityRange);
        if (l.type == "spot" && l.spot.innerConeAngle > l.spot.outerConeAngle && warnings) {
            std::ostringstream m;
            m << what << ": innerConeAngle " << l.spot.innerConeAngle << " is larger than outerConeAngle "
              << l.spot.outerConeAngle << "; the inner cone is taken equal to the outer one (a hard edge)";
            warnings->push_back({path.string(), 0, 0, m.str()});
        }
    }
    const auto default_material = static_cast<std::uint32_t>(model.materials.size());
    model.materials.push_back(Material{});
    for (const tinygltf::Material& mat : g.materials)
        if (mat.alphaMode == "BLEND" && warnings)
            warnings->push_back({path.string(), 0, 0, "material '" + mat.name + "': alpha blending is drawn opaque"});

    // Each glTF mesh becomes one shade mesh per triangle primitive.
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> mesh_parts(g.meshes.size()); // (mesh, material)
    std::size_t skipped = 0;
    for (std::size_t mi = 0; mi < g.meshes.size(); ++mi)
        for (const tinygltf::Primitive& p : g.meshes[mi].primitives) {
            const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                ++skipped;
                continue;
            }
            const auto pos = p.attributes.find("POSITION");
            if (pos == p.attributes.end()) fail(path, "mesh " + std::to_string(mi) + ": a primitive without POSITION");
            const std::vector<Vec3> positions = read_vec3(g, pos->second, path);
            std::vector<Vec3> normals;
            if (auto n = p.attributes.find("NORMAL"); n != p.attributes.end()) normals = read_vec3(g, n->second, path);
            if (!normals.empty() && normals.size() != positions.size())
                fail(path, "mesh " + std::to_string(mi) + ": NORMAL and POSITION counts differ");
            std::vector<Vec2> uvs;
            if (auto t = p.attributes.find("TEXCOORD_0"); t != p.attributes.end()) uvs = read_uv(g, t->second, path);
            if (!uvs.empty() && uvs.size() != positions.size())
                fail(path, "mesh " + std::to_string(mi) + ": TEXCOORD_0 and POSITION counts differ");
            std::vector<std::uint32_t> idx;
            if (p.indices >= 0)
                idx = read_indices(g, p.indices, path);
            else {
                idx.resize(positions.size());
                for (std::uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
            }
            for (std::uint32_t i : idx)
                if (i >= positions.size())
                    fail(path, "mesh " + std::to_string(mi) + ": index " + std::to_string(i) + " out of range");
            // Strips and fans to lists (glTF 2.0 spec, 3.7.2.1: strip winding alternates).
            std::vector<std::uint32_t> tri;
            if (mode == TINYGLTF_MODE_TRIANGLES)
                tri.assign(idx.begin(), idx.end() - static_cast<std::ptrdiff_t>(idx.size() % 3));
            else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP)
                for (std::size_t i = 2; i < idx.size(); ++i) {
                    if (i % 2 == 0)
                        tri.insert(tri.end(), {idx[i - 2], idx[i - 1], idx[i]});
                    else
                        tri.insert(tri.end(), {idx[i - 1], idx[i - 2], idx[i]});
                }
            else
                for (std::size_t i = 2; i < idx.size(); ++i) tri.insert(tri.end(), {idx[0], idx[i - 1], idx[i]});
            std::vector<MeshCorner> corners;
            corners.reserve(tri.size());
            for (std::uint32_t i : tri)
                corners.push_back({i, normals.empty() ? std::nullopt : std::optional<Vec3>(normals[i]),
                                   uvs.empty() ? std::nullopt : std::optional<Vec2>(uvs[i])});
            // Without normals the specification asks for flat normals: a zero crease angle.
            Mesh mesh = build_mesh(positions, corners, 0.0f);
            if (mesh.indices.empty()) continue;
            const std::uint32_t material = p.material >= 0 && p.material < static_cast<int>(g.materials.size())
                                               ? static_cast<std::uint32_t>(p.material)
                                               : default_material;
            mesh_parts[mi].push_back({static_cast<std::uint32_t>(model.meshes.size()), material});
            model.meshes.push_back(std::move(mesh));
        }
    if (skipped && warnings)
        warnings->push_back({path.string(), 0, 0,
                             std::to_string(skipped) + " point or line primitives skipped (shade draws triangles)"});

    // The node hierarchy of the default scene (or of every root node when there is none).
    std::vector<int> roots;
    if (!g.scenes.empty()) {
        const int sc = g.defaultScene >= 0 && g.defaultScene < static_cast<int>(g.scenes.size()) ? g.defaultScene : 0;
        roots = g.scenes[sc].nodes;
    } else {
        std::vector<bool> child(g.nodes.size(), false);
        for (const auto& n : g.nodes)
            for (int c : n.children)
                if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
        for (std::size_t i = 0; i < g.nodes.size(); ++i)
            if (!child[i]) roots.push_back(static_cast<int>(i));
    }
    std::vector<int> depth_guard(g.nodes.size(), 0);
    InstanceBudget budget(path);
    const auto walk = [&](auto&& self, int ni, const Mat4& parent, int depth) -> void {
        if (ni < 0 || ni >= static_cast<int>(g.nodes.size()))
            fail(path, "node " + std::to_string(ni) + " does not exist");
        if (depth > 256 || depth_guard[ni]) fail(path, "the node hierarchy has a cycle or is deeper than 256");
        depth_guard[ni] = 1;
        budget.visit();
        const tinygltf::Node& n = g.nodes[ni];
        const Mat4 world = parent * node_matrix(n);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                if (!kCoordinateRange.contains(world.m[r][c]))
                    fail(path, "node " + std::to_string(ni) + ": its transform (with its parents') overflows: " +
                                   out_of_range("an entry", world.m[r][c], kCoordinateRange));
        if (n.mesh >= 0 && n.mesh < static_cast<int>(mesh_parts.size()))
            for (auto [mesh, material] : mesh_parts[n.mesh]) {
                budget.add(model.meshes[mesh].indices.size() / 3);
                model.objects.push_back(
                    {n.name.empty() ? "node " + std::to_string(ni) : n.name, mesh, material, world, 0});
            }
        if (n.camera >= 0 && n.camera < static_cast<int>(g.cameras.size())) {
            const tinygltf::Camera& c = g.cameras[n.camera];
            Camera cam;
            cam.position = transform_point(world, {0, 0, 0});
            cam.look_at = transform_point(world, {0, 0, -1});
            cam.up = normalize(transform_vector(world, {0, 1, 0}));
            if (c.type == "orthographic") {
                cam.type = Camera::Type::orthographic;
                cam.height = static_cast<float>(2 * c.orthographic.ymag);
            } else {
                cam.fov = static_cast<float>(c.perspective.yfov);
            }
            if (cam.fov > 0 && cam.fov < kPi && cam.height > 0 && length(cam.look_at - cam.position) > 0)
                model.cameras.push_back(cam);
        }
        if (auto it = n.extensions.find("KHR_lights_punctual"); it != n.extensions.end() && it->second.Has("light")) {
            const int li = it->second.Get("light").GetNumberAsInt();
            if (li >= 0 && li < static_cast<int>(g.lights.size())) {
                const tinygltf::Light& l = g.lights[li];
                const Rgb color =
                    l.color.size() == 3 ? Rgb{float(l.color[0]), float(l.color[1]), float(l.color[2])} : Rgb{1, 1, 1};
                // Units (docs/models.md#gltf): candela (point, spot) and lux (directional) / 683.
                const Rgb c = color * static_cast<float>(l.intensity / 683.0);
                const LightColor lc{{0, 0, 0}, c, c};
                const Vec3 pos = transform_point(world, {0, 0, 0});
                const Vec3 dir = normalize(transform_vector(world, {0, 0, -1}));
                if (l.type == "directional")
                    model.lights.push_back(DirectionalLight{dir, lc});
                else if (l.type == "point")
                    model.lights.push_back(PointLight{pos, {}, lc, 0});
                else if (l.type == "spot") {
                    SpotLight s;
                    s.position = pos;
                    s.direction = dir;
                    s.cutoff = std::clamp(static_cast<float>(l.spot.outerConeAngle), 0.0f, kPi / 2);
                    // glTF's smooth fade from the inner to the outer cone, exactly (spot_cone_fade).
                    s.inner_cutoff = std::clamp(static_cast<float>(l.spot.innerConeAngle), 0.0f, s.cutoff);
                    s.color = lc;
                    model.lights.push_back(s);
                }
            }
        }
        for (int c : n.children) self(self, c, world, depth + 1);
        depth_guard[ni] = 0;
    };
    for (int r : roots) walk(walk, r, Mat4{}, 0);
    // A file of lights only (a light rig) is a model too; nothing at all is an error.
    if (model.objects.empty() && model.lights.empty()) fail(path, "the scene has no triangle meshes and no lights");
    return model;
}

} // namespace shade::detail
