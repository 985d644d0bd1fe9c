// load_model: one entry for every model format, chosen by extension.
#include <algorithm>

#include "model_loaders.h"

namespace shade {

std::filesystem::path resolve_reference(const std::filesystem::path& base_dir, const std::string& relative,
                                        bool allow_outside, const std::string& referrer) {
    namespace fs = std::filesystem;
    const fs::path rel(relative);
    const fs::path full = rel.is_absolute() ? rel : base_dir / rel;
    if (allow_outside) return full;
    std::error_code ec;
    // Absolute first: weakly_canonical leaves a relative path that does not exist relative, and a
    // missing file beside a model given by its bare name would then look outside the folder.
    const fs::path base = fs::weakly_canonical(fs::absolute(base_dir.empty() ? fs::path(".") : base_dir, ec), ec);
    const fs::path target = fs::weakly_canonical(fs::absolute(full, ec), ec);
    const auto [b, t] = std::mismatch(base.begin(), base.end(), target.begin(), target.end());
    if (ec || b != base.end())
        throw InputError(Diagnostic{referrer, 0, 0,
                                    "refers to '" + relative +
                                        "', outside the model's folder (pass --allow-outside-paths to allow it)"});
    return full;
}

std::optional<std::filesystem::path> find_reference(const std::filesystem::path& base_dir, std::string reference,
                                                    bool allow_outside, const std::string& referrer,
                                                    std::string* note) {
    namespace fs = std::filesystem;
    std::replace(reference.begin(), reference.end(), '\\', '/'); // Windows-style paths
    std::error_code ec;
    std::string problem;
    try {
        const fs::path full = resolve_reference(base_dir, reference, allow_outside, referrer);
        if (fs::exists(full, ec)) return full;
        problem = "'" + reference + "' not found";
    } catch (const InputError&) {
        problem = "'" + reference + "' lies outside the model's folder (pass --allow-outside-paths to read it)";
    }
    // Exporters often write the path of the author's machine (C:\Users\...\wood.png) while the
    // file itself sits beside the model: look for its base name there.
    const fs::path name = fs::path(reference).filename();
    const fs::path beside = base_dir / name;
    if (!name.empty() && name != "." && name != ".." && fs::path(reference) != name && fs::exists(beside, ec)) {
        if (note) *note = problem + "; using '" + name.string() + "' from the model's folder";
        return beside;
    }
    if (note) *note = problem;
    return std::nullopt;
}

Model load_model(const std::filesystem::path& path, float crease_angle, Warnings* warnings, bool allow_outside_paths) {
    const std::string ext = lower_extension(path);
    if (ext == ".obj") return load_obj_model(path, crease_angle, warnings, allow_outside_paths);
    if (ext == ".gltf" || ext == ".glb") return detail::load_gltf(path, warnings, allow_outside_paths);
    if (ext == ".dae" || ext == ".ply" || ext == ".stl")
        return detail::load_assimp(path, crease_angle, warnings, allow_outside_paths);
    throw InputError(Diagnostic{path.string(), 0, 0,
                                "unknown model format '" + ext + "' (expected " + choice_list(kModelExtensions) + ")"});
}

Model ModelCache::load(const std::filesystem::path& path, float crease_angle, Warnings* warnings,
                       bool allow_outside_paths) {
    std::error_code ec;
    const auto time = std::filesystem::last_write_time(path, ec);
    const auto size = ec ? 0 : std::filesystem::file_size(path, ec);
    const std::string key =
        path.lexically_normal().string() + "#" + std::to_string(crease_angle) + (allow_outside_paths ? "#outside" : "");
    if (!ec)
        if (auto it = m_entries.find(key);
            it != m_entries.end() && it->second.time == time && it->second.size == size) {
            if (warnings) warnings->insert(warnings->end(), it->second.warnings.begin(), it->second.warnings.end());
            return it->second.model;
        }
    Entry e{time, size, {}, {}};
    e.model = load_model(path, crease_angle, &e.warnings, allow_outside_paths);
    if (warnings) warnings->insert(warnings->end(), e.warnings.begin(), e.warnings.end());
    if (ec) return e.model; // no time or size to check against: not kept
    return (m_entries[key] = std::move(e)).model;
}

} // namespace shade
