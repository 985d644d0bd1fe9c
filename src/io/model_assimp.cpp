// COLLADA, PLY and STL through Assimp (Debian libassimp-dev): the node hierarchy with its
// transforms, triangle meshes (normals as the file gives them, else generated like ours), the
// classic materials (constant, lambert, phong, blinn), lights with their attenuation and cone,
// and cameras. docs/models.md#assimp gives the mapping.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "model_loaders.h"
#include "value_ranges.h"

namespace shade::detail {

namespace {

Mat4 to_mat4(const aiMatrix4x4& a) {
    Mat4 m;
    m.m = {{{a.a1, a.a2, a.a3, a.a4}, {a.b1, a.b2, a.b3, a.b4}, {a.c1, a.c2, a.c3, a.c4}, {a.d1, a.d2, a.d3, a.d4}}};
    return m;
}
Rgb to_rgb(const aiColor3D& c) { return {c.r, c.g, c.b}; }
// A colour checked against the scene reader's colour range (value_ranges.h): a negative or
// overflowing colour in the file is an error, not light that makes NaN pixels.
Rgb checked_rgb(const aiColor3D& c, const std::filesystem::path& path, const std::string& what) {
    const float v[3] = {c.r, c.g, c.b};
    for (int i = 0; i < 3; ++i)
        if (!kColorRange.contains(v[i]))
            throw InputError(
                Diagnostic{path.string(), 0, 0, out_of_range(what + "[" + std::to_string(i) + "]", v[i], kColorRange)});
    return to_rgb(c);
}
Vec3 to_vec(const aiVector3D& v) { return {v.x, v.y, v.z}; }

Material to_material(const aiMaterial& src, const std::filesystem::path& path, bool allow_outside, Warnings* warnings) {
    Material m;
    aiString name;
    if (src.Get(AI_MATKEY_NAME, name) == AI_SUCCESS && name.length > 0) m.name = name.C_Str();
    aiColor3D c;
    const std::string what = "material '" + m.name + "'";
    if (src.Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) m.diffuse = checked_rgb(c, path, what + " diffuse");
    m.ambient = m.diffuse;
    if (src.Get(AI_MATKEY_COLOR_AMBIENT, c) == AI_SUCCESS && (c.r > 0 || c.g > 0 || c.b > 0))
        m.ambient = checked_rgb(c, path, what + " ambient");
    m.specular = {0, 0, 0};
    if (src.Get(AI_MATKEY_COLOR_SPECULAR, c) == AI_SUCCESS) m.specular = checked_rgb(c, path, what + " specular");
    if (src.Get(AI_MATKEY_COLOR_EMISSIVE, c) == AI_SUCCESS) m.emission = checked_rgb(c, path, what + " emission");
    float f = 0;
    if (src.Get(AI_MATKEY_SHININESS, f) == AI_SUCCESS) {
        if (!kShininessRange.contains(f))
            throw InputError(Diagnostic{path.string(), 0, 0, out_of_range(what + " shininess", f, kShininessRange)});
        m.shininess = f;
    }
    if (src.Get(AI_MATKEY_REFRACTI, f) == AI_SUCCESS && f > 0) m.ior = f;
    int mode = aiShadingMode_Phong;
    src.Get(AI_MATKEY_SHADING_MODEL, mode);
    switch (mode) {
    case aiShadingMode_NoShading: // COLLADA <constant>: the emission only
        m.model = ReflectionModel::lambert;
        m.diffuse = m.ambient = m.specular = {0, 0, 0};
        break;
    case aiShadingMode_Flat:
    case aiShadingMode_Gouraud: // COLLADA <lambert>
        m.model = ReflectionModel::lambert;
        m.specular = {0, 0, 0};
        break;
    case aiShadingMode_Blinn:
        m.model = ReflectionModel::blinn_phong;
        break;
    default:
        m.model = ReflectionModel::phong;
        break; // <phong>, and what Assimp calls Phong
    }
    // The diffuse texture, relative to the model's folder.
    aiString tex;
    if (src.GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS && tex.length > 0) {
        const std::string file = tex.C_Str();
        if (file[0] == '*') {
            if (warnings)
                warnings->push_back({path.string(), 0, 0,
                                     "embedded textures are not read; material '" + m.name + "' keeps its colour"});
        } else {
            std::string note;
            const auto p = find_reference(path.parent_path(), file, allow_outside, path.string(), &note);
            if (!note.empty() && warnings)
                warnings->push_back(
                    {path.string(), 0, 0, "texture " + note + (p ? "" : "; using a checkerboard in its place")});
            m.color_map.texture = p ? load_texture(*p, true, Wrap::repeat, Wrap::repeat, warnings) : fallback_texture();
        }
    }
    return m;
}

} // namespace

Model load_assimp(const std::filesystem::path& path, float crease_angle, Warnings* warnings, bool allow_outside_paths) {
    const std::string ext = lower_extension(path);
    // Read once (regular files only), check what Assimp cannot survive, then parse from memory.
    const std::string bytes = read_file_bytes(path);
    if (ext == ".ply") check_ply(bytes, path);
    if (ext == ".dae") check_collada(bytes, path);
    Assimp::Importer importer;
    // Refuse absurd files before Assimp allocates for them.
    importer.SetPropertyInteger(AI_CONFIG_PP_SLM_VERTEX_LIMIT, 1 << 24);
    // Without meshes Assimp would draw the node hierarchy as a "skeleton" mesh of boxes: a light
    // rig must stay lights only.
    importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
    const aiScene* sc =
        importer.ReadFileFromMemory(bytes.data(), bytes.size(),
                                    aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_ValidateDataStructure |
                                        aiProcess_JoinIdenticalVertices,
                                    ext.c_str() + 1);
    if (!sc || !sc->mRootNode) {
        std::string e = importer.GetErrorString();
        throw InputError(Diagnostic{path.string(), 0, 0,
                                    "cannot read the model: " + (e.empty() ? std::string("unknown error") : e)});
    }
    // A file of lights only (a light rig) is a model too; Assimp marks it incomplete.
    if (((sc->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || sc->mNumMeshes == 0) && sc->mNumLights == 0)
        throw InputError(Diagnostic{path.string(), 0, 0, "the model has no meshes and no lights"});
    Model model;
    for (unsigned i = 0; i < sc->mNumMaterials; ++i)
        model.materials.push_back(to_material(*sc->mMaterials[i], path, allow_outside_paths, warnings));
    if (model.materials.empty()) model.materials.push_back(Material{});
    // Meshes: triangles only (points and lines are skipped).
    std::vector<int> mesh_index(sc->mNumMeshes, -1);
    std::size_t skipped = 0;
    for (unsigned i = 0; i < sc->mNumMeshes; ++i) {
        const aiMesh& am = *sc->mMeshes[i];
        if (!(am.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) {
            ++skipped;
            continue;
        }
        std::vector<Vec3> positions(am.mNumVertices);
        for (unsigned v = 0; v < am.mNumVertices; ++v) positions[v] = to_vec(am.mVertices[v]);
        std::vector<MeshCorner> corners;
        for (unsigned f = 0; f < am.mNumFaces; ++f) {
            const aiFace& face = am.mFaces[f];
            if (face.mNumIndices != 3) continue;
            for (int k = 0; k < 3; ++k) {
                const unsigned idx = face.mIndices[k];
                MeshCorner c{idx, std::nullopt, std::nullopt};
                if (am.mNormals) c.normal = to_vec(am.mNormals[idx]);
                // Assimp's texture v points up; shade's down.
                if (am.mTextureCoords[0]) c.uv = Vec2{am.mTextureCoords[0][idx].x, 1 - am.mTextureCoords[0][idx].y};
                corners.push_back(c);
            }
        }
        Mesh mesh = build_mesh(positions, corners, crease_angle);
        if (mesh.indices.empty()) continue;
        mesh_index[i] = static_cast<int>(model.meshes.size());
        model.meshes.push_back(std::move(mesh));
    }
    if (skipped && warnings)
        warnings->push_back(
            {path.string(), 0, 0, std::to_string(skipped) + " point or line meshes skipped (shade draws triangles)"});
    // The node hierarchy places the meshes, lights and cameras.
    std::map<std::string, Mat4> node_world;
    InstanceBudget budget(path);
    const auto walk = [&](auto&& self, const aiNode& node, const Mat4& parent) -> void {
        budget.visit();
        const Mat4 world = parent * to_mat4(node.mTransformation);
        for (const auto& row : world.m)
            for (float e : row)
                if (!kCoordinateRange.contains(e))
                    throw InputError(Diagnostic{path.string(), 0, 0,
                                                "node '" + std::string(node.mName.C_Str()) +
                                                    "': its transform (with its parents') overflows: " +
                                                    out_of_range("an entry", e, kCoordinateRange)});
        node_world[node.mName.C_Str()] = world;
        for (unsigned k = 0; k < node.mNumMeshes; ++k) {
            const int mi = mesh_index[node.mMeshes[k]];
            if (mi < 0) continue;
            const unsigned mat = std::min(sc->mMeshes[node.mMeshes[k]]->mMaterialIndex,
                                          static_cast<unsigned>(model.materials.size() - 1));
            budget.add(model.meshes[mi].indices.size() / 3);
            model.objects.push_back({node.mName.C_Str(), static_cast<std::uint32_t>(mi), mat, world, 0});
        }
        for (unsigned k = 0; k < node.mNumChildren; ++k) self(self, *node.mChildren[k], world);
    };
    walk(walk, *sc->mRootNode, Mat4{});
    if (model.objects.empty() && sc->mNumLights == 0)
        throw InputError(Diagnostic{path.string(), 0, 0, "the model has no triangles"});
    for (unsigned i = 0; i < sc->mNumLights; ++i) {
        const aiLight& al = *sc->mLights[i];
        const auto it = node_world.find(al.mName.C_Str());
        const Mat4 w = it != node_world.end() ? it->second : Mat4{};
        const std::string what = "light '" + std::string(al.mName.C_Str()) + "'";
        LightColor c{checked_rgb(al.mColorAmbient, path, what + " ambient"),
                     checked_rgb(al.mColorDiffuse, path, what + " diffuse"),
                     checked_rgb(al.mColorSpecular, path, what + " specular")};
        const Attenuation att{al.mAttenuationConstant, al.mAttenuationLinear, al.mAttenuationQuadratic};
        const bool att_ok = att.constant + att.linear + att.quadratic > 0;
        const Vec3 pos = transform_point(w, to_vec(al.mPosition));
        const Vec3 dir = normalize(transform_vector(w, to_vec(al.mDirection)));
        if (al.mType == aiLightSource_DIRECTIONAL) {
            model.lights.push_back(DirectionalLight{dot(dir, dir) > 0 ? dir : Vec3{0, -1, 0}, c});
        } else if (al.mType == aiLightSource_POINT) {
            model.lights.push_back(PointLight{pos, att_ok ? att : Attenuation{}, c, 0});
        } else if (al.mType == aiLightSource_SPOT) {
            SpotLight s;
            s.position = pos;
            s.direction = dot(dir, dir) > 0 ? dir : Vec3{0, -1, 0};
            s.cutoff = std::clamp(al.mAngleOuterCone, 0.0f, kPi / 2);
            // The file's inner cone with glTF's smooth fade (spot_cone_fade); Assimp sets the inner
            // cone equal to the outer one when the file gives none (a hard edge).
            s.inner_cutoff = std::clamp(al.mAngleInnerCone, 0.0f, s.cutoff);
            s.attenuation = att_ok ? att : Attenuation{};
            s.color = c;
            model.lights.push_back(s);
        } else if (warnings) {
            warnings->push_back(
                {path.string(), 0, 0, "light '" + std::string(al.mName.C_Str()) + "' of an unsupported type skipped"});
        }
    }
    for (unsigned ci = 0; ci < sc->mNumCameras; ++ci) {
        const aiCamera& ac = *sc->mCameras[ci];
        const auto it = node_world.find(ac.mName.C_Str());
        const Mat4 w = it != node_world.end() ? it->second : Mat4{};
        Camera cam;
        cam.position = transform_point(w, to_vec(ac.mPosition));
        cam.look_at = cam.position + normalize(transform_vector(w, to_vec(ac.mLookAt)));
        cam.up = normalize(transform_vector(w, to_vec(ac.mUp)));
        // Assimp's COLLADA importer stores the full horizontal angle (2 atan(aspect tan(yfov / 2)))
        // although its documentation says half; shade's fov is the full vertical angle.
        const float aspect = ac.mAspect > 0 ? ac.mAspect : 4.0f / 3.0f;
        cam.fov = std::clamp(2 * std::atan(std::tan(ac.mHorizontalFOV / 2) / aspect), radians(1), radians(170));
        if (length(cam.look_at - cam.position) > 0 && length(cross(cam.look_at - cam.position, cam.up)) > 1e-6f)
            model.cameras.push_back(cam);
    }
    return model;
}

} // namespace shade::detail
