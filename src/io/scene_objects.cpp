// The `objects` of a JSON scene (docs/scene-format.md#objects): shapes, meshes and model files
// with their transforms, materials and lights, each file read once per scene.

#include "scene_reader.h"

namespace shade {

namespace scene_json {

namespace {

// ---- objects ----------------------------------------------------------------------------------

std::optional<Mat4> read_transform(Reader& r, const Value& v, const std::string& what) {
    if (!r.object(v, what, {"translate", "rotate", "scale", "matrix"})) return std::nullopt;
    if (const Value* m = v.find("matrix")) {
        if (v.members.size() > 1) r.error(v, what + ": 'matrix' cannot be combined with translate/rotate/scale");
        const auto n = r.numbers(*m, what + ".matrix", 16, -1e30, 1e30);
        if (!n) return std::nullopt;
        Mat4 t;
        for (int i = 0; i < 16; ++i) t.m[i / 4][i % 4] = (*n)[i];
        if (determinant(t) == 0) {
            r.error(*m, what + ".matrix: the matrix is singular");
            return std::nullopt;
        }
        return t;
    }
    Mat4 tr, rot, sc;
    read_if(v, "translate", tr, [&](const Value& x) -> std::optional<Mat4> {
        const auto t = r.vec3(x, what + ".translate");
        return t ? std::optional(translate(*t)) : std::nullopt;
    });
    read_if(v, "rotate", rot, [&](const Value& x) -> std::optional<Mat4> {
        const auto n = r.numbers(x, what + ".rotate", 4, -1e30, 1e30);
        if (!n) return std::nullopt;
        const Vec3 axis{(*n)[1], (*n)[2], (*n)[3]};
        if (!(length(axis) > 0)) {
            r.error(x, what + ".rotate: [angle, x, y, z] needs a non-zero axis");
            return std::nullopt;
        }
        return rotate(radians((*n)[0]), axis);
    });
    read_if(v, "scale", sc, [&](const Value& x) -> std::optional<Mat4> {
        std::optional<Vec3> s;
        if (x.is_number()) {
            if (auto d = r.number(x, what + ".scale", -1e30, 1e30)) s = Vec3{1, 1, 1} * static_cast<float>(*d);
        } else {
            s = r.vec3(x, what + ".scale");
        }
        if (!s) return std::nullopt;
        if (s->x == 0 || s->y == 0 || s->z == 0) {
            r.error(x, what + ".scale: a zero scale flattens the object (singular transform)");
            return std::nullopt;
        }
        return scale(*s);
    });
    return tr * rot * sc; // scale first, then rotate, then translate
}

// A model file loaded once: its meshes and materials, consecutive in the Scene from these
// indices, and its objects (indices relative to them) and lights, to be placed per use.
struct LoadedModel {
    std::uint32_t first_mesh = 0, first_material = 0;
    std::vector<Object> objects;
    std::vector<Light> lights;
    std::vector<std::string> material_names; // as the file names them
};

} // namespace

Light transform_light(const Light& light, const Mat4& m) {
    return std::visit(
        [&](auto l) -> Light {
            if constexpr (requires { l.position; }) l.position = transform_point(m, l.position);
            if constexpr (requires { l.direction; }) l.direction = normalize(transform_vector(m, l.direction));
            return l;
        },
        light);
}

void read_objects(Reader& r, const Value& v, Scene& s) {
    std::map<std::string, LoadedModel> mesh_cache; // each model file read once per scene
    if (!v.is_array()) {
        r.error(v, std::string("objects: expected an array, found ") + json::type_name(v.type));
        return;
    }
    static constexpr std::string_view kShapes[] = {"sphere", "plane", "box", "teapot"};
    // The scene's own material names, copied: s.materials grows while objects are read.
    std::vector<std::string> scene_material_names;
    for (const Material& m : s.materials) scene_material_names.push_back(m.name);
    const std::vector<std::string_view> material_names(scene_material_names.begin(), scene_material_names.end());
    // The triangles the built-in shapes ask for, in all, counted before any is made: a few
    // lines of JSON must not tessellate billions (values out of range are reported below).
    {
        constexpr double kMaxShapeTriangles = double(1 << 24);
        const auto param = [](const Value& o, const char* key, double fallback, double hi) {
            const Value* p = o.find(key);
            return p && p->is_number() ? std::clamp(p->number, 1.0, hi) : fallback;
        };
        double triangles = 0;
        for (const Value& o : v.items) {
            const Value* shape = o.is_object() ? o.find("shape") : nullptr;
            if (!shape || !shape->is_string()) continue;
            if (shape->string == "sphere") {
                const double n = std::floor(param(o, "segments", 64, 4096));
                triangles += 2 * n * std::max(std::floor(n / 2), 2.0);
            } else if (shape->string == "teapot") {
                const double n = std::floor(param(o, "subdivisions", 8, 512));
                triangles += 2.0 * 32 * n * n;
            } else if (shape->string == "plane") {
                const Value* c = o.find("checker");
                const double n = c && c->is_object() ? std::floor(param(*c, "squares", 8, 4096)) : 1;
                triangles += 2 * n * n;
            } else if (shape->string == "box") {
                triangles += 12;
            }
        }
        if (triangles > kMaxShapeTriangles) {
            char size[32];
            std::snprintf(size, sizeof size, "%.0f", triangles);
            r.error(v, std::string("objects: the shapes ask for ") + size + " triangles in all (about " +
                           std::to_string(static_cast<long long>(triangles * 100 / (1 << 30)) + 1) +
                           " GiB), more than the limit of " + std::to_string(1 << 24) +
                           "; use fewer segments or subdivisions");
            return;
        }
    }
    for (std::size_t i = 0; i < v.items.size(); ++i) {
        const Value& o = v.items[i];
        const std::string what = "objects[" + std::to_string(i) + "]";
        if (!r.object(o, what,
                      {"name", "shape", "mesh", "material", "transform", "radius", "segments", "size", "subdivisions",
                       "crease_angle", "checker", "override_materials"}))
            continue;
        Object obj;
        obj.name = what;
        read_if(o, "name", obj.name, [&](const Value& x) { return r.string(x, what + ".name"); });
        const Value* shape = o.find("shape");
        const Value* mesh = o.find("mesh");
        if ((shape != nullptr) == (mesh != nullptr)) {
            r.error(o, what + ": needs exactly one of 'shape' (sphere, plane, box, teapot) or 'mesh' (an OBJ file)");
            continue;
        }
        LoadedModel model; // for a mesh file
        // A checkerboard plane is two objects: the even cells with the object's material, the odd
        // cells with the checker's.
        struct Checker {
            int squares;
            std::string material;
            const Value* at;
        };
        std::optional<Checker> checker;
        Mesh checker_mesh;
        // Each shape (and a mesh) has its own parameters; any other one is an error.
        int shape_id = -1;
        if (shape) {
            if (auto id = r.name(*shape, what + ".shape", kShapes))
                shape_id = *id;
            else
                continue;
        }
        static const std::vector<std::string_view> kParams[] = {{"radius", "segments"},
                                                                {"size", "checker"},
                                                                {"size"},
                                                                {"subdivisions"},
                                                                {"crease_angle", "override_materials"}};
        const auto& params = kParams[shape_id >= 0 ? shape_id : 4];
        for (auto key : {"radius", "segments", "size", "subdivisions", "crease_angle", "checker", "override_materials"})
            if (const Value* p = o.find(key); p && std::find(params.begin(), params.end(), key) == params.end())
                r.error(*p,
                        what + "." + key + ": not a parameter of " +
                            (shape_id >= 0 ? "shape '" + std::string(kShapes[shape_id]) + "'" : std::string("a mesh")));
        if (shape_id >= 0) {
            Mesh m;
            if (shape_id == 0) {
                float radius = 1;
                int segments = 64;
                read_if(o, "radius", radius, [&](const Value& x) { return r.number(x, what + ".radius", 1e-9, 1e30); });
                read_if(o, "segments", segments,
                        [&](const Value& x) { return r.integer(x, what + ".segments", 3, 4096); });
                m = make_sphere(radius, segments);
                obj.sphere_radius = radius; // exact in the ray tracer
            } else if (shape_id == 1) {
                float size = 10;
                read_if(o, "size", size, [&](const Value& x) { return r.number(x, what + ".size", 1e-9, 1e30); });
                m = make_plane(size);
                if (const Value* c = o.find("checker"); c && r.object(*c, what + ".checker", {"squares", "material"})) {
                    int squares = 8;
                    read_if(*c, "squares", squares,
                            [&](const Value& x) { return r.integer(x, what + ".checker.squares", 1, 4096); });
                    std::string other;
                    read_if(*c, "material", other,
                            [&](const Value& x) { return r.string(x, what + ".checker.material"); });
                    checker = Checker{squares, other, c->find("material") ? c->find("material") : c};
                    m = make_plane(size, squares, 0);
                    checker_mesh = make_plane(size, squares, 1);
                }
            } else if (shape_id == 2) {
                Vec3 size{1, 1, 1};
                if (const Value* p = o.find("size")) {
                    if (p->is_number()) {
                        if (auto d = r.number(*p, what + ".size", 1e-9, 1e30))
                            size = Vec3{1, 1, 1} * static_cast<float>(*d);
                    } else if (auto n = r.numbers(*p, what + ".size", 3, 1e-9, 1e30)) {
                        size = {(*n)[0], (*n)[1], (*n)[2]};
                    }
                }
                m = make_box(size);
            } else {
                int subdivisions = 8;
                read_if(o, "subdivisions", subdivisions,
                        [&](const Value& x) { return r.integer(x, what + ".subdivisions", 1, 512); });
                m = make_teapot(subdivisions);
            }
            obj.mesh = static_cast<std::uint32_t>(s.meshes.size());
            s.meshes.push_back(std::move(m));
        } else {
            float crease = kDefaultCreaseAngle;
            if (const Value* c = o.find("crease_angle"))
                if (auto d = r.number(*c, what + ".crease_angle", 0, 180)) crease = radians(static_cast<float>(*d));
            const auto file = r.string(*mesh, what + ".mesh");
            if (!file) continue;
            const std::filesystem::path path = r.base() / *file;
            const std::string key = path.lexically_normal().string() + "#" + std::to_string(crease);
            if (auto it = mesh_cache.find(key); it != mesh_cache.end()) {
                model = it->second;
            } else {
                const std::string ext = lower_extension(path);
                if (std::find(std::begin(kModelExtensions), std::end(kModelExtensions), ext) ==
                    std::end(kModelExtensions)) {
                    r.error(*mesh, what + ".mesh: '" + *file + "' is not a supported model format (expected " +
                                       choice_list(kModelExtensions) + ")");
                    continue;
                }
                try {
                    Model loaded = r.models ? r.models->load(path, crease, &r.warnings, r.allow_outside_paths)
                                            : load_model(path, crease, &r.warnings, r.allow_outside_paths);
                    model = {static_cast<std::uint32_t>(s.meshes.size()),
                             static_cast<std::uint32_t>(s.materials.size()),
                             loaded.objects,
                             loaded.lights,
                             {}};
                    for (const Material& m : loaded.materials) model.material_names.push_back(m.name);
                    for (Mesh& m : loaded.meshes) s.meshes.push_back(std::move(m));
                    for (Material m : loaded.materials) {
                        m.name = *file + ":" + m.name; // the file's materials, apart from the scene's
                        s.materials.push_back(m);
                    }
                } catch (const InputError& e) {
                    r.error(*mesh, what + ".mesh: cannot load '" + *file + "'");
                    r.errors.insert(r.errors.end(), e.diagnostics().begin(), e.diagnostics().end());
                    continue;
                }
                mesh_cache[key] = model;
            }
        }
        // Materials by name; "default" exists implicitly.
        const auto material_index = [&](const std::string& name, const Value* at,
                                        const std::string& field) -> std::optional<std::uint32_t> {
            auto it = std::find_if(s.materials.begin(), s.materials.end(),
                                   [&](const Material& mt) { return mt.name == name; });
            if (it == s.materials.end()) {
                if (name != "default") {
                    r.error(*at, field + ": no material named '" + name + "'" + did_you_mean(name, material_names));
                    return std::nullopt;
                }
                s.materials.push_back(Material{});
                it = s.materials.end() - 1;
            }
            return static_cast<std::uint32_t>(it - s.materials.begin());
        };
        std::string material = "default";
        read_if(o, "material", material, [&](const Value& x) { return r.string(x, what + ".material"); });
        const bool own_materials = mesh && !o.find("material"); // a model file keeps its MTL materials
        const auto mi =
            own_materials ? std::optional<std::uint32_t>(0)
                          : material_index(material, o.find("material") ? o.find("material") : &o, what + ".material");
        if (!mi) continue;
        obj.material = *mi;
        if (const Value* t = o.find("transform")) {
            if (auto m4 = read_transform(r, *t, what + ".transform")) obj.world_from_object = *m4;
        }
        if (mesh) {
            // "override_materials": {"name in the file": "scene material"} replaces some of them.
            std::map<std::uint32_t, std::uint32_t> replaced;
            if (const Value* ov = o.find("override_materials")) {
                if (!ov->is_object())
                    r.error(*ov,
                            what + ".override_materials: expected an object of \"file material\": \"scene material\"");
                for (std::size_t k = 0; ov->is_object() && k < ov->members.size(); ++k) {
                    const auto& [from, to] = ov->members[k];
                    const auto at = std::find(model.material_names.begin(), model.material_names.end(), from);
                    if (at == model.material_names.end()) {
                        const std::vector<std::string_view> names(model.material_names.begin(),
                                                                  model.material_names.end());
                        r.error(ov->key_pos[k], what + ".override_materials: the model has no material '" + from + "'" +
                                                    did_you_mean(from, names));
                        continue;
                    }
                    const auto target = r.string(to, what + ".override_materials." + from);
                    if (!target) continue;
                    if (const auto idx = material_index(*target, &to, what + ".override_materials." + from))
                        replaced[static_cast<std::uint32_t>(at - model.material_names.begin())] = *idx;
                }
            }
            for (const Object& mo : model.objects) {
                Object part = obj;
                part.mesh = model.first_mesh + mo.mesh;
                if (own_materials) part.material = model.first_material + mo.material;
                if (auto it = replaced.find(mo.material); own_materials && it != replaced.end())
                    part.material = it->second;
                part.world_from_object = obj.world_from_object * mo.world_from_object;
                if (model.objects.size() > 1) part.name = obj.name + " [" + mo.name + "]";
                s.objects.push_back(part);
            }
            for (const Light& l : model.lights) s.lights.push_back(transform_light(l, obj.world_from_object));
            continue;
        }
        s.objects.push_back(obj);
        if (checker) {
            const auto other = material_index(checker->material.empty() ? "default" : checker->material, checker->at,
                                              what + ".checker.material");
            if (!other) continue;
            Object odd = obj;
            odd.name = obj.name + " (checker)";
            odd.material = *other;
            odd.mesh = static_cast<std::uint32_t>(s.meshes.size());
            s.meshes.push_back(std::move(checker_mesh));
            s.objects.push_back(odd);
        }
    }
}

} // namespace scene_json

} // namespace shade
