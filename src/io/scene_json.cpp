// The JSON scene format (docs/scene-format.md): camera, image, ambient, lights, materials,
// objects and render settings. Every field is checked for type and range; unknown fields and
// names are errors with a "did you mean"; all diagnostics of the file are collected and thrown
// together. Light types live in one table (kLightTypes) next to the one function that reads them.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "json.h"
#include "shade/io.h"
#include "value_ranges.h"

namespace shade {

namespace {

using json::Value;

class Reader {
  public:
    Reader(std::string file, std::filesystem::path base_dir) : m_file(std::move(file)), m_base(std::move(base_dir)) {}

    bool allow_outside_paths = false; // passed on to model loaders
    ModelCache* models = nullptr;     // model files kept between reads, when the caller has one

    std::vector<Diagnostic> errors;
    Warnings warnings;

    void error(json::Position at, std::string msg) { errors.push_back({m_file, at.line, at.column, std::move(msg)}); }
    void error(const Value& at, std::string msg) { error(at.pos, std::move(msg)); }
    const std::string& file() const { return m_file; }
    const std::filesystem::path& base() const { return m_base; }

    /// Checks that `v` is an object whose keys are all in `allowed`.
    bool object(const Value& v, const std::string& what, const std::vector<std::string_view>& allowed) {
        if (!v.is_object()) {
            error(v, what + ": expected an object, found " + json::type_name(v.type));
            return false;
        }
        for (std::size_t i = 0; i < v.members.size(); ++i) {
            const std::string& key = v.members[i].first;
            if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
                std::string list;
                for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
                std::string hint = did_you_mean(key, allowed);
                error(v.key_pos[i], what + ": unknown field '" + key + "'" +
                                        (hint.empty() ? " (expected one of: " + list + ")" : hint));
            }
        }
        return true;
    }

    std::optional<double> number(const Value& v, const std::string& what, double lo, double hi) {
        if (!v.is_number()) {
            error(v, what + ": expected a number, found " + json::type_name(v.type));
            return std::nullopt;
        }
        if (!detail::ValueRange{lo, hi}.contains(v.number)) {
            error(v, detail::out_of_range(what, v.number, {lo, hi}));
            return std::nullopt;
        }
        return v.number;
    }
    std::optional<double> number(const Value& v, const std::string& what, detail::ValueRange range) {
        return number(v, what, range.lo, range.hi);
    }

    std::optional<int> integer(const Value& v, const std::string& what, int lo, int hi) {
        const auto d = number(v, what, lo, hi);
        if (!d) return std::nullopt;
        if (std::floor(*d) != *d) {
            error(v, what + ": expected a whole number");
            return std::nullopt;
        }
        return static_cast<int>(*d);
    }

    std::optional<bool> boolean(const Value& v, const std::string& what) {
        if (v.type != Value::Type::boolean) {
            error(v, what + ": expected true or false, found " + json::type_name(v.type));
            return std::nullopt;
        }
        return v.boolean;
    }

    std::optional<std::string> string(const Value& v, const std::string& what) {
        if (!v.is_string()) {
            error(v, what + ": expected a string, found " + json::type_name(v.type));
            return std::nullopt;
        }
        return v.string;
    }

    template <std::size_t N>
    std::optional<int> name(const Value& v, const std::string& what, const std::string_view (&names)[N]) {
        const auto s = string(v, what);
        if (!s) return std::nullopt;
        const int i = find_name(*s, names);
        if (i < 0) {
            std::string list;
            for (auto n : names) list += (list.empty() ? "" : ", ") + std::string(n);
            const std::vector<std::string_view> cands(std::begin(names), std::end(names));
            error(v, what + ": unknown value '" + *s + "'" + did_you_mean(*s, cands) + ", expected one of: " + list);
            return std::nullopt;
        }
        return i;
    }

    std::optional<std::vector<float>> numbers(const Value& v, const std::string& what, std::size_t count, double lo,
                                              double hi) {
        if (!v.is_array() || v.items.size() != count) {
            error(v, what + ": expected an array of " + std::to_string(count) + " numbers, found " +
                         (v.is_array() ? std::to_string(v.items.size()) + " items"
                                       : std::string(json::type_name(v.type))));
            return std::nullopt;
        }
        std::vector<float> out;
        bool ok = true;
        for (std::size_t i = 0; i < count; ++i) {
            const auto d = number(v.items[i], what + "[" + std::to_string(i) + "]", lo, hi);
            ok &= d.has_value();
            out.push_back(d ? static_cast<float>(*d) : 0.0f);
        }
        return ok ? std::optional(out) : std::nullopt;
    }

    std::optional<Vec3> vec3(const Value& v, const std::string& what) {
        const auto n = numbers(v, what, 3, -1e30, 1e30);
        if (!n) return std::nullopt;
        return Vec3{(*n)[0], (*n)[1], (*n)[2]};
    }

    std::optional<Vec3> direction(const Value& v, const std::string& what) {
        const auto d = vec3(v, what);
        if (!d) return std::nullopt;
        if (!(length(*d) > 0)) {
            error(v, what + ": a direction must not be the zero vector");
            return std::nullopt;
        }
        return normalize(*d);
    }

    /// An RGB colour: [r, g, b] (each >= 0) or a single number (grey).
    std::optional<Rgb> color(const Value& v, const std::string& what) {
        if (v.is_number()) {
            const auto d = number(v, what, detail::kColorRange);
            if (!d) return std::nullopt;
            const auto f = static_cast<float>(*d);
            return Rgb{f, f, f};
        }
        const auto n = numbers(v, what, 3, detail::kColorRange.lo, detail::kColorRange.hi);
        if (!n) return std::nullopt;
        return Rgb{(*n)[0], (*n)[1], (*n)[2]};
    }

  private:
    std::string m_file;
    std::filesystem::path m_base;
};

/// The path tracer's own default depth: when neither the file nor the caller chose a depth (the
/// caller left RenderOptions' default), path tracing gets default_max_depth(path).
void settle_max_depth(RenderOptions& o, bool file_sets_depth) {
    if (!file_sets_depth && o.renderer == Renderer::path && o.max_depth == RenderOptions{}.max_depth)
        o.max_depth = default_max_depth(Renderer::path);
}

template <class T, class F> void read_if(const Value& obj, std::string_view key, T& target, F&& read) {
    if (const Value* v = obj.find(key))
        if (auto r = read(*v)) target = static_cast<T>(*r);
}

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
                  {"renderer", "shading", "lighting", "spp", "threads", "cull", "two_sided", "exposure", "tonemap",
                   "max_depth", "light_samples", "seed", "white", "dither", "path_sampling", "russian_roulette",
                   "time"}))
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

// A light of a model, moved by the transform that places the model.
Light transform_light(const Light& light, const Mat4& m) {
    return std::visit(
        [&](auto l) -> Light {
            if constexpr (requires { l.position; }) l.position = transform_point(m, l.position);
            if constexpr (requires { l.direction; }) l.direction = normalize(transform_vector(m, l.direction));
            return l;
        },
        light);
}

void read_objects(Reader& r, const Value& v, Scene& s, std::map<std::string, LoadedModel>& mesh_cache) {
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
                    r.error(*mesh,
                            what + ".mesh: '" + *file +
                                "' is not a supported model format (expected " + choice_list(kModelExtensions) + ")");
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

} // namespace

namespace {
// Apply one override to the parsed document (see SceneOverride).
void apply_override(Value& root, const SceneOverride& o, const std::string& file) {
    const auto fail = [&](const std::string& what) {
        throw InputError(Diagnostic{file, 0, 0, "--set " + o.path + "=" + o.value + ": " + what});
    };
    Value replacement;
    try {
        replacement = json::parse(o.value, "--set");
    } catch (const InputError& e) {
        // A bare word is a string; what starts like a number, array, object or string is JSON
        // that failed (1e400: "number out of range").
        if (!o.value.empty() && std::string_view("-+.0123456789[{\"").find(o.value[0]) != std::string_view::npos)
            fail(e.diagnostics().front().message);
        replacement.type = Value::Type::string;
        replacement.string = o.value;
    }
    Value* at = &root;
    std::size_t start = 0;
    while (true) {
        const std::size_t dot = o.path.find('.', start);
        const std::string key = o.path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (key.empty()) fail("empty field name in the path");
        Value* next = nullptr;
        if (at->is_array()) {
            std::size_t index = 0;
            const auto res = std::from_chars(key.data(), key.data() + key.size(), index);
            if (res.ec != std::errc() || res.ptr != key.data() + key.size() || index >= at->items.size())
                fail("'" + key + "' is not an index of the array (it has " + std::to_string(at->items.size()) +
                     " items)");
            next = &at->items[index];
        } else {
            if (at->type == Value::Type::null) at->type = Value::Type::object;
            if (!at->is_object()) fail("'" + key + "' is inside " + json::type_name(at->type) + ", not an object");
            for (auto& [k, v] : at->members)
                if (k == key) next = &v;
            // A field of a material that does not exist is a typo, not a new material.
            if (!next && at == root.find("materials") && dot != std::string::npos) {
                std::vector<std::string_view> names;
                for (const auto& m : at->members) names.push_back(m.first);
                fail("the scene has no material '" + key + "'" + did_you_mean(key, names));
            }
            if (!next) {
                at->members.push_back({key, Value{}});
                at->key_pos.push_back({});
                next = &at->members.back().second;
            }
        }
        at = next;
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    *at = std::move(replacement);
}
} // namespace

Scene parse_scene(std::string_view text, const std::string& name, const std::filesystem::path& base_dir,
                  RenderOptions& options, Warnings* warnings, const std::vector<SceneOverride>& overrides,
                  ModelCache* models) {
    Value root = json::parse(text, name);
    for (const SceneOverride& o : overrides) apply_override(root, o, name);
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
        std::map<std::string, LoadedModel> mesh_cache;
        if (const Value* v = root.find("objects")) read_objects(r, *v, s, mesh_cache);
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

namespace {
// A model given directly (docs/cli.md#rendering-a-model-file): the file's camera, or one from the
// front-right and above at the distance where the model's projected extent fills kFill of the
// frame; the file's lights, or a three-point rig around the camera's view (none when the model
// has emissive surfaces: they are its lights); and, with RenderOptions::ground, a floor under it.
constexpr float kFill = 0.8f;

// The camera looking along unit `dir` at a centre from the distance where every vertex of the
// scene projects inside kFill of a perspective frame (vertical field of view fov, aspect width /
// height): the distance for a centre, then the centre moved to the middle of the projected
// extent, a few times, so that the model's extent, not its bounding box's centre, is framed.
void frame_model(const Scene& s, Vec3 c, Vec3 dir, float aspect, Camera& cam) {
    const Vec3 right = normalize(cross(dir, Vec3{0, 1, 0})), up = cross(right, dir);
    const float ty = std::tan(cam.fov / 2), tx = ty * aspect;
    std::vector<Vec3> points;
    for (const Object& o : s.objects)
        for (const Vec3& q : s.meshes[o.mesh].positions) points.push_back(transform_point(o.world_from_object, q));
    float d = 0;
    for (int pass = 0; pass < 4; ++pass) {
        d = 0;
        for (const Vec3& q : points) {
            const Vec3 p = q - c;
            const float z = dot(p, dir); // a point at depth z is d + z from the camera
            d = std::max({d, std::abs(dot(p, right)) / (kFill * tx) - z, std::abs(dot(p, up)) / (kFill * ty) - z});
        }
        float x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        for (const Vec3& q : points) {
            const Vec3 p = q - c;
            const float depth = std::max(d + dot(p, dir), 1e-6f);
            x0 = std::min(x0, dot(p, right) / depth), x1 = std::max(x1, dot(p, right) / depth);
            y0 = std::min(y0, dot(p, up) / depth), y1 = std::max(y1, dot(p, up) / depth);
        }
        if (points.empty()) break;
        c += right * (0.5f * (x0 + x1) * d) + up * (0.5f * (y0 + y1) * d);
    }
    cam.look_at = c;
    cam.position = c - dir * d;
}

Scene scene_for_model(Model model, RenderOptions& options) {
    Scene s;
    s.meshes = std::move(model.meshes);
    s.materials = std::move(model.materials);
    s.objects = std::move(model.objects);
    const Bounds3 b = s.bounds();
    const float radius = std::max(length(b.hi - b.lo) * 0.5f, 1e-6f);
    if (model.camera) {
        s.camera = *model.camera; // the file's own camera
    } else {
        const Vec3 c = b.center();
        const Vec3 dir = -normalize(Vec3{0.6f, 0.45f, 1.0f}); // the view direction
        s.camera.fov = radians(40);
        frame_model(s, c, dir, static_cast<float>(options.width) / static_cast<float>(options.height), s.camera);
        if (length(s.camera.position - s.camera.look_at) < radius * 0.1f)
            s.camera.position = s.camera.look_at - dir * radius; // a flat model seen edge-on
    }
    if (options.ground && !b.empty()) {
        // A Lambert floor just below the model, wide enough to catch its shadows.
        Material floor;
        floor.name = "ground";
        floor.model = ReflectionModel::lambert;
        floor.diffuse = floor.ambient = {0.6f, 0.6f, 0.6f};
        floor.specular = {0, 0, 0};
        s.materials.push_back(floor);
        s.meshes.push_back(make_plane(radius * 12));
        s.objects.push_back({"ground", static_cast<std::uint32_t>(s.meshes.size() - 1),
                             static_cast<std::uint32_t>(s.materials.size() - 1),
                             translate({b.center().x, b.lo.y - radius * 1e-3f, b.center().z}), 0});
    }
    if (!model.lights.empty()) {
        s.lights = std::move(model.lights); // the file's own lights, and nothing added
        return s;
    }
    // Emissive surfaces are the model's own lights: a rig added to them would light it twice.
    const bool emissive = std::any_of(s.objects.begin(), s.objects.end(), [&](const Object& o) {
        return o.material < s.materials.size() && max_component(s.materials[o.material].emission) > 0;
    });
    if (emissive) return s;
    // The three-point rig in the camera's frame (f forward, r right, u up): a key light above and
    // to the left of the camera (about 50 degrees off its axis, so the model shows form, not a flat
    // front), a dimmer fill from the right near the eye's height, and a rim light from behind
    // and above that outlines the silhouette.
    const Vec3 f = normalize(s.camera.look_at - s.camera.position);
    const Vec3 r = normalize(cross(f, s.camera.up)), u = cross(r, f);
    const auto light = [&](Vec3 towards_light, float diffuse, float specular) {
        return DirectionalLight{-normalize(towards_light),
                                {{0, 0, 0}, Rgb{1, 1, 1} * diffuse, Rgb{1, 1, 1} * specular}};
    };
    s.ambient = {0.05f, 0.05f, 0.05f};
    s.lights.push_back(light(-0.7f * r + 0.8f * u - 0.6f * f, 0.9f, 0.9f)); // key
    s.lights.push_back(light(0.9f * r + 0.1f * u - 0.5f * f, 0.3f, 0));     // fill
    s.lights.push_back(light(0.2f * r + 0.6f * u + 0.8f * f, 0.4f, 0.4f));  // rim
    return s;
}
} // namespace

std::string scene_json_with_overrides(std::string_view text, const std::string& name,
                                      const std::vector<SceneOverride>& overrides) {
    Value root = json::parse(text, name);
    for (const SceneOverride& o : overrides) apply_override(root, o, name);
    return json::write(root);
}

std::string model_scene_json(const std::filesystem::path& path, bool allow_outside_paths) {
    Model model = load_model(path, kDefaultCreaseAngle, nullptr, allow_outside_paths);
    const bool own_lights = !model.lights.empty(); // placed by the object that uses the model
    RenderOptions unused;
    const Scene s = scene_for_model(std::move(model), unused);
    const auto number = [](double x) {
        Value v;
        v.type = Value::Type::number;
        v.number = x;
        return v;
    };
    const auto triple = [&](float a, float b, float c) {
        Value v;
        v.type = Value::Type::array;
        v.items = {number(a), number(b), number(c)};
        return v;
    };
    const auto vec = [&](Vec3 x) { return triple(x.x, x.y, x.z); };
    const auto object = [](std::vector<json::Member> members) {
        Value v;
        v.type = Value::Type::object;
        v.members = std::move(members);
        v.key_pos.resize(v.members.size());
        return v;
    };
    const auto text = [](std::string x) {
        Value v;
        v.type = Value::Type::string;
        v.string = std::move(x);
        return v;
    };
    const Camera& c = s.camera;
    std::vector<json::Member> camera = {{"position", vec(c.position)}, {"look_at", vec(c.look_at)}, {"up", vec(c.up)}};
    if (c.type == Camera::Type::orthographic) {
        camera.push_back({"type", text("orthographic")});
        camera.push_back({"height", number(c.height)});
    } else {
        camera.push_back({"fov", number(degrees(c.fov))});
    }
    if (c.near > 0) camera.push_back({"near", number(c.near)});
    if (c.far > 0) camera.push_back({"far", number(c.far)});
    Value lights;
    lights.type = Value::Type::array;
    if (!own_lights)
        for (const Light& l : s.lights) // the default rig: directional lights only
            if (const auto* d = std::get_if<DirectionalLight>(&l))
                lights.items.push_back(object({{"type", text("directional")},
                                               {"direction", vec(d->direction)},
                                               {"ambient", vec(d->color.ambient)},
                                               {"diffuse", vec(d->color.diffuse)},
                                               {"specular", vec(d->color.specular)}}));
    Value objects;
    objects.type = Value::Type::array;
    objects.items.push_back(object({{"mesh", text(path.filename().string())}}));
    return json::write(object({{"camera", object(std::move(camera))},
                               {"ambient", vec(s.ambient)},
                               {"lights", std::move(lights)},
                               {"objects", std::move(objects)}}));
}

Scene load_scene(const std::filesystem::path& path, RenderOptions& options, Warnings* warnings,
                 const std::vector<SceneOverride>& overrides, ModelCache* models) {
    const std::string ext = lower_extension(path);
    if (std::find(std::begin(kModelExtensions), std::end(kModelExtensions), ext) != std::end(kModelExtensions)) {
        if (!overrides.empty())
            throw InputError(Diagnostic{path.string(), 0, 0, "--set needs a scene file, not a model file"});
        Model model = load_model(path, kDefaultCreaseAngle, warnings, options.allow_outside_paths);
        if (model.objects.empty()) // a light rig: nothing to frame or see on its own
            throw InputError(
                Diagnostic{path.string(), 0, 0,
                           "the model holds only lights; place it in a scene file beside the objects it lights"});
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
