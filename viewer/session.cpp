// The viewer's scene and its edits (see session.h).
#include "session.h"

#include <charconv>
#include <cstdio>

namespace shade::view {

namespace {
bool is_model_file(const std::filesystem::path& p) {
    const std::string ext = lower_extension(p);
    return std::find(std::begin(kModelExtensions), std::end(kModelExtensions), ext) != std::end(kModelExtensions);
}

// Whether override path `p` is `prefix` or lies below it.
bool below(const std::string& p, const std::string& prefix) {
    return p == prefix || (p.size() > prefix.size() && p.starts_with(prefix) && p[prefix.size()] == '.');
}
} // namespace

std::string json_number(double x) {
    char buf[32];
    const float f = static_cast<float>(x);
    const auto r = std::to_chars(buf, buf + sizeof buf, f); // shortest form of the float
    return std::string(buf, r.ptr);
}
std::string json_vec3(Vec3 v) {
    return "[" + json_number(v.x) + ", " + json_number(v.y) + ", " + json_number(v.z) + "]";
}

Session::Session(std::filesystem::path path, std::vector<SceneOverride> overrides, bool allow_outside_paths)
    : m_path(std::move(path)), m_is_model(is_model_file(m_path)), m_allow_outside(allow_outside_paths),
      m_overrides(std::move(overrides)) {
    m_text = m_is_model ? model_scene_json(m_path, m_allow_outside) : read_text_file(m_path);
    std::error_code ec;
    m_mtime = std::filesystem::last_write_time(m_path, ec);
    read(true);
    m_file_camera = m_camera;
}

std::vector<SceneOverride> Session::all_overrides() const {
    std::vector<SceneOverride> all; // the dragged camera first: a later `set camera.fov` wins
    if (m_camera_edited) {
        all.push_back({"camera.position", json_vec3(m_camera.position)});
        all.push_back({"camera.look_at", json_vec3(m_camera.look_at)});
        all.push_back({"camera.up", json_vec3(m_camera.up)});
        if (m_camera.type == Camera::Type::perspective)
            all.push_back({"camera.fov", json_number(degrees(m_camera.fov))});
    }
    all.insert(all.end(), m_overrides.begin(), m_overrides.end());
    return all;
}

bool Session::read(bool rethrow) {
    try {
        const std::vector<SceneOverride> all = all_overrides();
        RenderOptions o;
        o.allow_outside_paths = m_allow_outside;
        o.spp = o.max_depth = kUnsetOption;
        const std::string name = m_path.string();
        std::string text; // the document with the overrides applied, for the panels
        Scene s = parse_scene(m_text, name, m_path.parent_path(), o, nullptr, all, &m_models, &text);
        if (std::string e = settle_options(o); !e.empty()) throw InputError(Diagnostic{name, 0, 0, "render.spp: " + e});
        nlohmann::json doc = nlohmann::json::parse(text);
        m_camera = s.camera;
        m_scene = std::make_shared<const Scene>(std::move(s));
        m_options = o;
        m_document = std::move(doc);
        m_error.clear();
        ++m_version;
        return true;
    } catch (const InputError& e) {
        if (rethrow) throw;
        m_error.clear();
        for (const Diagnostic& d : e.diagnostics()) m_error += (m_error.empty() ? "" : "\n") + d.to_string();
    } catch (const std::exception& e) {
        m_error = e.what();
    }
    return false;
}

bool Session::set(const std::string& path, const std::string& value) {
    const auto old = m_overrides;
    bool found = false;
    for (SceneOverride& o : m_overrides)
        if (o.path == path) o.value = value, found = true;
    if (!found) m_overrides.push_back({path, value});
    if (read()) return true;
    m_overrides = old;
    return false;
}

bool Session::unset(const std::string& path) {
    const auto old = m_overrides;
    std::erase_if(m_overrides, [&](const SceneOverride& o) { return below(o.path, path); });
    if (read()) return true;
    m_overrides = old;
    return false;
}

bool Session::replace(const std::string& path, const std::string& value) {
    const auto old = m_overrides;
    std::erase_if(m_overrides, [&](const SceneOverride& o) { return below(o.path, path); });
    m_overrides.push_back({path, value});
    if (read()) return true;
    m_overrides = old;
    return false;
}

void Session::set_camera(const Camera& c) {
    m_camera = c;
    m_camera_edited = true;
    std::erase_if(m_overrides, [](const SceneOverride& o) { return below(o.path, "camera"); });
    auto s = std::make_shared<Scene>(*m_scene);
    s->camera = c;
    m_scene = std::move(s);
}

void Session::reset_camera() {
    m_camera_edited = false;
    std::erase_if(m_overrides, [](const SceneOverride& o) { return below(o.path, "camera"); });
    read();
}

bool Session::reload_if_changed() {
    std::error_code ec;
    const auto t = std::filesystem::last_write_time(m_path, ec);
    if (ec || t == m_mtime) return false;
    m_mtime = t;
    try {
        m_text = m_is_model ? model_scene_json(m_path, m_allow_outside) : read_text_file(m_path);
    } catch (const InputError& e) {
        m_error = e.diagnostics().empty() ? "cannot read the file" : e.diagnostics()[0].to_string();
        return false;
    }
    return read();
}

std::string Session::saved_json(const std::filesystem::path& out) const {
    std::vector<SceneOverride> all = all_overrides();
    if (m_is_model) {
        const auto from = std::filesystem::absolute(out).parent_path();
        const auto model = std::filesystem::absolute(m_path);
        all.push_back({"objects.0.mesh", nlohmann::json(model.lexically_relative(from).generic_string()).dump()});
    }
    return scene_json_with_overrides(m_text, m_path.string(), all);
}

} // namespace shade::view
