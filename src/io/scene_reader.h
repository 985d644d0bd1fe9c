// The strict JSON scene reader shared by the files of the scene format (scene_json.cpp:
// camera, image, render, lights, materials, environment and the entry points; scene_objects.cpp;
// scene_overrides.cpp; scene_zero_config.cpp). Internal to the library.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "json.h"
#include "shade/io.h"
#include "value_ranges.h"

namespace shade::scene_json {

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
inline void settle_max_depth(RenderOptions& o, bool file_sets_depth) {
    if (!file_sets_depth && o.renderer == Renderer::path && o.max_depth == RenderOptions{}.max_depth)
        o.max_depth = default_max_depth(Renderer::path);
}

template <class T, class F> void read_if(const Value& obj, std::string_view key, T& target, F&& read) {
    if (const Value* v = obj.find(key))
        if (auto r = read(*v)) target = static_cast<T>(*r);
}

/// The `objects` array (scene_objects.cpp).
void read_objects(Reader& r, const Value& v, Scene& s);
/// Apply one override to the parsed document (see SceneOverride; scene_overrides.cpp).
void apply_override(Value& root, const SceneOverride& o, const std::string& file);
/// A light of a model, moved by the transform `m` (scene_objects.cpp).
Light transform_light(const Light& light, const Mat4& m);
/// The scene of a model file given directly: its camera or a framing one, its lights or a rig,
/// and with RenderOptions::ground a floor (scene_zero_config.cpp).
Scene scene_for_model(Model model, RenderOptions& options);
/// The scene file that says what scene_for_model(model, options) makes of the model file at `path`
/// (z_up, model_camera and ground included): one object {"mesh": "<file name>"}, so it reads back
/// relative to the model's folder (scene_zero_config.cpp).
std::string model_scene_text(const std::filesystem::path& path, Model model, const RenderOptions& options);

} // namespace shade::scene_json
