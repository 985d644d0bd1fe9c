// The JSON scene format (docs/scene-format.md): camera, image, ambient, lights, materials,
// objects and render settings. Every field is checked for type and range; unknown fields and
// names are errors with a "did you mean"; all diagnostics of the file are collected and thrown
// together. Light types live in one table (kLightTypes) next to the one function that reads them.

#include <fstream>
#include <sstream>

#include "scene_reader.h"

namespace shade {

namespace scene_json {

namespace {

// ---- camera, image, render -------------------------------------------------------------------

void read_camera(Reader& r, const Value& v, Camera& c) {
    if (!r.object(v, "camera",
                  {"type", "position", "look_at", "up", "fov", "height", "near", "far", "aperture", "focus_distance"}))
        return;
    static constexpr std::string_view kTypes[] = {"perspective", "orthographic"};
    read_if(v, "type", c.type, [&](const Value& x) { return r.name(x, "camera.type", kTypes); });
    read_if(v, "position", c.position, [&](const Value& x) { return r.vec3(x, "camera.position"); });
    read_if(v, "look_at", c.look_at, [&](const Value& x) { return r.vec3(x, "camera.look_at"); });
    read_if(v, "up", c.up, [&](const Value& x) { return r.direction(x, "camera.up"); });
    if (const Value* f = v.find("fov")) {
        if (c.type != Camera::Type::perspective)
            r.error(*f, "camera.fov: only a perspective camera has a fov (use height)");
        if (auto d = r.number(*f, "camera.fov", 1e-3, 179.9)) c.fov = radians(static_cast<float>(*d));
    }
    if (const Value* h = v.find("height")) {
        if (c.type != Camera::Type::orthographic)
            r.error(*h, "camera.height: only an orthographic camera has a height (use fov)");
        read_if(v, "height", c.height, [&](const Value& x) { return r.number(x, "camera.height", 1e-9, 1e30); });
    }
    // The thin lens: only a perspective camera has one (an orthographic camera's rays are parallel).
    for (const char* field : {"aperture", "focus_distance"})
        if (const Value* x = v.find(field); x && c.type != Camera::Type::perspective)
            r.error(*x, std::string("camera.") + field + ": only a perspective camera has a lens");
    read_if(v, "aperture", c.aperture, [&](const Value& x) { return r.number(x, "camera.aperture", 0, 1e30); });
    read_if(v, "focus_distance", c.focus_distance,
            [&](const Value& x) { return r.number(x, "camera.focus_distance", 0, 1e30); });
    read_if(v, "near", c.near, [&](const Value& x) { return r.number(x, "camera.near", 0, 1e30); });
    read_if(v, "far", c.far, [&](const Value& x) { return r.number(x, "camera.far", 0, 1e30); });
    if (c.near > 0 && c.far > 0 && c.far <= c.near) r.error(v, "camera: far must be greater than near");
    if (length(c.look_at - c.position) == 0)
        r.error(v, "camera: look_at must differ from position");
    else if (length(cross(normalize(c.look_at - c.position), c.up)) < 1e-6f)
        r.error(v, "camera: up must not be parallel to the viewing direction");
}

void read_image(Reader& r, const Value& v, RenderOptions& o) {
    if (!r.object(v, "image", {"width", "height"})) return;
    read_if(v, "width", o.width, [&](const Value& x) { return r.integer(x, "image.width", 1, 16384); });
    read_if(v, "height", o.height, [&](const Value& x) { return r.integer(x, "image.height", 1, 16384); });
}

void read_render(Reader& r, const Value& v, RenderOptions& o) {
    if (!r.object(v, "render",
                  {"renderer", "shading", "lighting", "math", "spp", "threads", "cull", "two_sided", "exposure",
                   "tonemap", "max_depth", "light_samples", "seed", "white", "dither", "path_sampling",
                   "russian_roulette", "time"}))
        return;
    read_if(v, "white", o.sensor.white, [&](const Value& x) { return r.number(x, "render.white", 1e-6, 1e30); });
    read_if(v, "dither", o.sensor.dither, [&](const Value& x) { return r.boolean(x, "render.dither"); });
    read_if(v, "renderer", o.renderer, [&](const Value& x) { return r.name(x, "render.renderer", kRendererNames); });
    read_if(v, "max_depth", o.max_depth, [&](const Value& x) { return r.integer(x, "render.max_depth", 0, 1024); });
    read_if(v, "path_sampling", o.path_sampling,
            [&](const Value& x) { return r.name(x, "render.path_sampling", kPathSamplingNames); });
    read_if(v, "russian_roulette", o.russian_roulette,
            [&](const Value& x) { return r.boolean(x, "render.russian_roulette"); });
    read_if(v, "time", o.time_limit, [&](const Value& x) { return r.number(x, "render.time", 0, 1e30); });
    read_if(v, "light_samples", o.light_samples,
            [&](const Value& x) { return r.integer(x, "render.light_samples", 1, 4096); });
    if (const Value* x = v.find("seed"))
        if (auto d = r.number(*x, "render.seed", 0, 4294967295.0)) o.seed = static_cast<std::uint32_t>(*d);
    read_if(v, "shading", o.shading, [&](const Value& x) { return r.name(x, "render.shading", kShadingNames); });
    read_if(v, "lighting", o.lighting, [&](const Value& x) { return r.name(x, "render.lighting", kLightingNames); });
    read_if(v, "math", o.math, [&](const Value& x) { return r.name(x, "render.math", kMathNames); });
    // The widest range of any renderer: the limit of the renderer finally chosen (256 for raster
    // and trace) is checked by the caller, once the command line has had its say.
    read_if(v, "spp", o.spp, [&](const Value& x) { return r.integer(x, "render.spp", 1, max_spp(Renderer::path)); });
    read_if(v, "threads", o.threads, [&](const Value& x) { return r.integer(x, "render.threads", 0, 1024); });
    read_if(v, "cull", o.cull, [&](const Value& x) { return r.name(x, "render.cull", kCullNames); });
    read_if(v, "two_sided", o.two_sided, [&](const Value& x) { return r.boolean(x, "render.two_sided"); });
    read_if(v, "exposure", o.sensor.exposure, [&](const Value& x) { return r.number(x, "render.exposure", -64, 64); });
    read_if(v, "tonemap", o.sensor.tonemap, [&](const Value& x) { return r.name(x, "render.tonemap", kToneMapNames); });
}

// ---- lights -----------------------------------------------------------------------------------

std::optional<Attenuation> read_attenuation(Reader& r, const Value& v, const std::string& what) {
    const auto n = r.numbers(v, what, 3, 0, 1e30);
    if (!n) return std::nullopt;
    if ((*n)[0] + (*n)[1] + (*n)[2] <= 0) {
        r.error(v, what + ": kc + kl + kq must be > 0 (the light would be infinitely bright)");
        return std::nullopt;
    }
    return Attenuation{(*n)[0], (*n)[1], (*n)[2]};
}

LightColor read_light_color(Reader& r, const Value& v, const std::string& what) {
    Rgb color{1, 1, 1};
    float intensity = 1;
    read_if(v, "color", color, [&](const Value& x) { return r.color(x, what + ".color"); });
    read_if(v, "intensity", intensity,
            [&](const Value& x) { return r.number(x, what + ".intensity", detail::kIntensityRange); });
    LightColor c{{0, 0, 0}, color, color};
    read_if(v, "ambient", c.ambient, [&](const Value& x) { return r.color(x, what + ".ambient"); });
    read_if(v, "diffuse", c.diffuse, [&](const Value& x) { return r.color(x, what + ".diffuse"); });
    read_if(v, "specular", c.specular, [&](const Value& x) { return r.color(x, what + ".specular"); });
    c.ambient *= intensity;
    c.diffuse *= intensity;
    c.specular *= intensity;
    return c;
}

// One row per light type: its scene-file name, its own fields, and how to read them.
struct LightType {
    std::string_view name;
    std::vector<std::string_view> fields;
    Light (*read)(Reader&, const Value&, const std::string&, LightColor);
};

const LightType kLightTypes[] = {
    {"directional",
     {"direction"},
     [](Reader& r, const Value& v, const std::string& what, LightColor c) -> Light {
         DirectionalLight l;
         l.color = c;
         read_if(v, "direction", l.direction, [&](const Value& x) { return r.direction(x, what + ".direction"); });
         return l;
     }},
    {"point",
     {"position", "attenuation", "radius"},
     [](Reader& r, const Value& v, const std::string& what, LightColor c) -> Light {
         PointLight l;
         l.color = c;
         read_if(v, "position", l.position, [&](const Value& x) { return r.vec3(x, what + ".position"); });
         read_if(v, "attenuation", l.attenuation,
                 [&](const Value& x) { return read_attenuation(r, x, what + ".attenuation"); });
         read_if(v, "radius", l.radius, [&](const Value& x) { return r.number(x, what + ".radius", 0, 1e30); });
         return l;
     }},
    {"spot",
     {"position", "direction", "cutoff", "inner_cutoff", "exponent", "attenuation", "radius"},
     [](Reader& r, const Value& v, const std::string& what, LightColor c) -> Light {
         SpotLight l;
         l.color = c;
         read_if(v, "position", l.position, [&](const Value& x) { return r.vec3(x, what + ".position"); });
         read_if(v, "direction", l.direction, [&](const Value& x) { return r.direction(x, what + ".direction"); });
         if (const Value* x = v.find("cutoff"))
             if (auto d = r.number(*x, what + ".cutoff", detail::kConeDegrees))
                 l.cutoff = radians(static_cast<float>(*d));
         if (const Value* x = v.find("inner_cutoff"))
             if (auto d = r.number(*x, what + ".inner_cutoff", detail::kConeDegrees)) {
                 if (radians(static_cast<float>(*d)) > l.cutoff) {
                     std::ostringstream m;
                     m << what << ".inner_cutoff: " << *d << " is larger than the cutoff (" << degrees(l.cutoff) << ")";
                     r.error(*x, m.str());
                 } else
                     l.inner_cutoff = radians(static_cast<float>(*d));
             }
         read_if(v, "exponent", l.exponent, [&](const Value& x) { return r.number(x, what + ".exponent", 0, 1e6); });
         read_if(v, "attenuation", l.attenuation,
                 [&](const Value& x) { return read_attenuation(r, x, what + ".attenuation"); });
         read_if(v, "radius", l.radius, [&](const Value& x) { return r.number(x, what + ".radius", 0, 1e30); });
         return l;
     }},
};

void read_lights(Reader& r, const Value& v, Scene& s) {
    if (!v.is_array()) {
        r.error(v, std::string("lights: expected an array, found ") + json::type_name(v.type));
        return;
    }
    std::vector<std::string_view> type_names;
    for (const auto& t : kLightTypes) type_names.push_back(t.name);
    for (std::size_t i = 0; i < v.items.size(); ++i) {
        const Value& l = v.items[i];
        const std::string what = "lights[" + std::to_string(i) + "]";
        if (!l.is_object()) {
            r.error(l, what + ": expected an object, found " + json::type_name(l.type));
            continue;
        }
        const Value* type = l.find("type");
        if (!type) {
            r.error(l, what + ": missing field 'type' (directional, point or spot)");
            continue;
        }
        const auto name = r.string(*type, what + ".type");
        if (!name) continue;
        const LightType* lt = nullptr;
        for (const auto& t : kLightTypes)
            if (t.name == *name) lt = &t;
        if (!lt) {
            r.error(*type, what + ".type: unknown light type '" + *name + "'" + did_you_mean(*name, type_names) +
                               ", expected directional, point or spot");
            continue;
        }
        std::vector<std::string_view> allowed = {"type", "color", "intensity", "ambient", "diffuse", "specular"};
        allowed.insert(allowed.end(), lt->fields.begin(), lt->fields.end());
        r.object(l, what, allowed);
        s.lights.push_back(lt->read(r, l, what, read_light_color(r, l, what)));
    }
}

// ---- materials --------------------------------------------------------------------------------

void read_materials(Reader& r, const Value& v, Scene& s) {
    if (!v.is_object()) {
        r.error(v, std::string("materials: expected an object of named materials, found ") + json::type_name(v.type));
        return;
    }
    const auto& kModels = kReflectionModelNames;
    static constexpr std::string_view kFresnel[] = {"none", "schlick", "dielectric", "conductor", "conductor-approx"};
    for (const auto& [name, m] : v.members) {
        const std::string what = "materials." + name;
        Material mat;
        mat.name = name;
        if (!r.object(m, what,
                      {"model",
                       "emission",
                       "ambient",
                       "diffuse",
                       "specular",
                       "shininess",
                       "reflection",
                       "transmission",
                       "ior",
                       "absorption",
                       "fresnel",
                       "f0",
                       "eta",
                       "k",
                       "metal",
                       "fresnel_specular",
                       "base_color",
                       "metallic",
                       "roughness",
                       "specular_weight",
                       "two_sided_emission",
                       "normalized"}))
            continue;
        // A named metal is a conductor mirror: its measured eta and k, reflection 1 and no diffuse
        // unless the material says otherwise (docs/scene-format.md#materials).
        if (const Value* metal = m.find("metal"))
            if (auto n = r.string(*metal, what + ".metal")) {
                if (const MeasuredMetal* mm = find_metal(*n)) {
                    mat.fresnel = FresnelMode::conductor;
                    mat.eta = mm->eta;
                    mat.k = mm->k;
                    mat.reflection = {1, 1, 1};
                    mat.diffuse = {0, 0, 0};
                } else {
                    std::vector<std::string_view> names;
                    for (const MeasuredMetal& x : measured_metals()) names.push_back(x.name);
                    std::string list;
                    for (auto x : names) list += (list.empty() ? "" : ", ") + std::string(x);
                    r.error(*metal, what + ".metal: unknown metal '" + *n + "'" + did_you_mean(*n, names) +
                                        ", expected one of: " + list);
                }
            }
        read_if(m, "model", mat.model, [&](const Value& x) { return r.name(x, what + ".model", kModels); });
        read_if(m, "emission", mat.emission, [&](const Value& x) { return r.color(x, what + ".emission"); });
        read_if(m, "two_sided_emission", mat.two_sided_emission,
                [&](const Value& x) { return r.boolean(x, what + ".two_sided_emission"); });
        read_if(m, "normalized", mat.normalized, [&](const Value& x) { return r.boolean(x, what + ".normalized"); });
        read_if(m, "diffuse", mat.diffuse, [&](const Value& x) { return r.color(x, what + ".diffuse"); });
        mat.ambient = mat.diffuse; // documented default: ka = kd
        read_if(m, "ambient", mat.ambient, [&](const Value& x) { return r.color(x, what + ".ambient"); });
        read_if(m, "specular", mat.specular, [&](const Value& x) { return r.color(x, what + ".specular"); });
        read_if(m, "shininess", mat.shininess,
                [&](const Value& x) { return r.number(x, what + ".shininess", detail::kShininessRange); });
        read_if(m, "reflection", mat.reflection, [&](const Value& x) { return r.color(x, what + ".reflection"); });
        read_if(m, "transmission", mat.transmission,
                [&](const Value& x) { return r.color(x, what + ".transmission"); });
        read_if(m, "ior", mat.ior, [&](const Value& x) { return r.number(x, what + ".ior", detail::kIorRange); });
        read_if(m, "absorption", mat.absorption, [&](const Value& x) { return r.color(x, what + ".absorption"); });
        read_if(m, "fresnel", mat.fresnel, [&](const Value& x) { return r.name(x, what + ".fresnel", kFresnel); });
        if (const Value* x = m.find("f0")) mat.f0 = r.color(*x, what + ".f0");
        read_if(m, "eta", mat.eta, [&](const Value& x) { return r.color(x, what + ".eta"); });
        read_if(m, "k", mat.k, [&](const Value& x) { return r.color(x, what + ".k"); });
        read_if(m, "base_color", mat.base_color, [&](const Value& x) { return r.color(x, what + ".base_color"); });
        read_if(m, "metallic", mat.metallic,
                [&](const Value& x) { return r.number(x, what + ".metallic", detail::kUnitRange); });
        read_if(m, "roughness", mat.roughness,
                [&](const Value& x) { return r.number(x, what + ".roughness", detail::kUnitRange); });
        read_if(m, "specular_weight", mat.specular_weight,
                [&](const Value& x) { return r.number(x, what + ".specular_weight", 0, 1e3); });
        if (mat.model == ReflectionModel::pbr && !m.find("ambient")) mat.ambient = mat.base_color * (1 - mat.metallic);
        read_if(m, "fresnel_specular", mat.fresnel_specular,
                [&](const Value& x) { return r.boolean(x, what + ".fresnel_specular"); });
        for (const char* c : {"reflection", "transmission"})
            if (const Value* x = m.find(c); x && max_component(c[0] == 'r' ? mat.reflection : mat.transmission) > 1)
                r.error(*x, what + "." + c + ": a weight above 1 would create energy; expected values in [0, 1]");
        const bool conductor = mat.fresnel == FresnelMode::conductor || mat.fresnel == FresnelMode::conductor_approx;
        if (conductor && max_component(mat.transmission) > 0)
            r.error(m.find("transmission") ? *m.find("transmission") : m,
                    what + ": a conductor transmits nothing (remove 'transmission' or use a dielectric Fresnel)");
        if (conductor && (mat.eta.x <= 0 || mat.eta.y <= 0 || mat.eta.z <= 0))
            r.error(m.find("eta") ? *m.find("eta") : m, what + ".eta: a conductor needs eta > 0 in every channel");
        if (mat.f0 && max_component(*mat.f0) > 1) r.error(*m.find("f0"), what + ".f0: expected values in [0, 1]");
        if ((m.find("f0") != nullptr) && mat.fresnel != FresnelMode::schlick)
            r.error(*m.find("f0"), what + ".f0: only used with \"fresnel\": \"schlick\"");
        s.materials.push_back(mat);
    }
}

// ---- environment ------------------------------------------------------------------------------

void read_environment(Reader& r, const Value& v, Scene& s) {
    if (!r.object(v, "environment",
                  {"color", "file", "intensity", "rotation", "illuminate", "ambient_from_environment"}))
        return;
    Environment& e = s.environment;
    read_if(v, "color", e.color, [&](const Value& x) { return r.color(x, "environment.color"); });
    read_if(v, "intensity", e.intensity,
            [&](const Value& x) { return r.number(x, "environment.intensity", detail::kIntensityRange); });
    if (const Value* x = v.find("rotation"))
        if (auto d = r.number(*x, "environment.rotation", -36000, 36000)) e.rotation = radians(static_cast<float>(*d));
    if (const Value* x = v.find("file")) {
        if (v.find("color")) r.error(*x, "environment: give either 'color' or 'file', not both");
        if (auto f = r.string(*x, "environment.file")) {
            try {
                e.image = std::make_shared<EnvironmentImage>(load_environment_image(r.base() / *f));
            } catch (const InputError& err) {
                r.error(*x, "environment.file: cannot load '" + *f + "'");
                r.errors.insert(r.errors.end(), err.diagnostics().begin(), err.diagnostics().end());
            }
        }
    }
    read_if(v, "illuminate", e.illuminate, [&](const Value& x) { return r.boolean(x, "environment.illuminate"); });
    bool derive = false;
    read_if(v, "ambient_from_environment", derive,
            [&](const Value& x) { return r.boolean(x, "environment.ambient_from_environment"); });
    if (derive) s.ambient += environment_mean(e);
}

} // namespace

} // namespace scene_json

using namespace scene_json;

Scene parse_scene(std::string_view text, const std::string& name, const std::filesystem::path& base_dir,
                  RenderOptions& options, Warnings* warnings, const std::vector<SceneOverride>& overrides,
                  ModelCache* models, std::string* document) {
    Value root = json::parse(text, name);
    for (const SceneOverride& o : overrides) apply_override(root, o, name);
    if (document) *document = json::write(root);
    Reader r(name, base_dir);
    r.allow_outside_paths = options.allow_outside_paths;
    r.models = models;
    Scene s;
    if (r.object(
            root, "scene",
            {"camera", "image", "ambient", "environment", "lights", "materials", "objects", "render", "description"})) {
        RenderOptions o = options;
        if (const Value* v = root.find("camera")) read_camera(r, *v, s.camera);
        if (const Value* v = root.find("image")) read_image(r, *v, o);
        const Value* render = root.find("render");
        if (render) read_render(r, *render, o);
        settle_max_depth(o, render && render->is_object() && render->find("max_depth"));
        read_if(root, "ambient", s.ambient, [&](const Value& x) { return r.color(x, "ambient"); });
        if (const Value* v = root.find("environment")) read_environment(r, *v, s);
        if (const Value* v = root.find("lights")) read_lights(r, *v, s);
        if (const Value* v = root.find("materials")) read_materials(r, *v, s);
        if (const Value* v = root.find("objects")) read_objects(r, *v, s);
        if (const Value* v = root.find("description")) r.string(*v, "description");
        if (r.errors.empty()) options = o;
    }
    if (r.errors.empty())
        for (Diagnostic d : s.validate()) {
            d.file = name;
            r.errors.push_back(std::move(d));
        }
    if (warnings) warnings->insert(warnings->end(), r.warnings.begin(), r.warnings.end());
    if (!r.errors.empty()) throw InputError(std::move(r.errors));
    return s;
}

Scene load_scene(const std::filesystem::path& path, RenderOptions& options, Warnings* warnings,
                 const std::vector<SceneOverride>& overrides, ModelCache* models) {
    const std::string ext = lower_extension(path);
    if (std::find(std::begin(kModelExtensions), std::end(kModelExtensions), ext) != std::end(kModelExtensions)) {
        // With overrides, the model's scene file (model_scene_text) is read with them applied, so
        // --set checks and changes it as it would a scene file; the model reports its warnings then.
        Model model =
            load_model(path, kDefaultCreaseAngle, overrides.empty() ? warnings : nullptr, options.allow_outside_paths);
        if (model.objects.empty()) // a light rig: nothing to frame or see on its own
            throw InputError(
                Diagnostic{path.string(), 0, 0,
                           "the model holds only lights; place it in a scene file beside the objects it lights"});
        if (const std::size_t n = model.cameras.size(); options.model_camera > static_cast<int>(n))
            throw InputError(Diagnostic{path.string(), 0, 0,
                                        "--camera " + std::to_string(options.model_camera) + ": the model has " +
                                            (n == 0 ? std::string("no cameras (expected file or auto)")
                                                    : std::to_string(n) + (n == 1 ? " camera" : " cameras") +
                                                          " (expected 1.." + std::to_string(n) + ", file or auto)")});
        if (!overrides.empty())
            return parse_scene(scene_json::model_scene_text(path, std::move(model), options), path.string(),
                               path.parent_path(), options, warnings, overrides, models);
        Scene s = scene_for_model(std::move(model), options);
        settle_max_depth(options, false);
        if (auto d = s.validate(); !d.empty()) throw InputError(std::move(d));
        return s;
    }
    if (ext != ".json")
        throw InputError(Diagnostic{path.string(), 0, 0,
                                    "unknown scene format '" + ext +
                                        "' (expected .json, or a model: " + choice_list(kModelExtensions) + ")"});
    return parse_scene(read_text_file(path), path.string(), path.parent_path(), options, warnings, overrides, models);
}

} // namespace shade
