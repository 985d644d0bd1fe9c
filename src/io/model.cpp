// load_model: one entry for every model format, chosen by extension.
#include "model_loaders.h"

namespace shade {

std::filesystem::path resolve_reference(const std::filesystem::path& base_dir, const std::string& relative,
                                        bool allow_outside, const std::string& referrer) {
    namespace fs = std::filesystem;
    const fs::path rel(relative);
    const fs::path full = rel.is_absolute() ? rel : base_dir / rel;
    if (allow_outside) return full;
    std::error_code ec;
    const fs::path base = fs::weakly_canonical(base_dir.empty() ? fs::path(".") : base_dir, ec);
    const fs::path target = fs::weakly_canonical(full, ec);
    const auto [b, t] = std::mismatch(base.begin(), base.end(), target.begin(), target.end());
    if (ec || b != base.end())
        throw InputError(Diagnostic{referrer, 0, 0,
                                    "refers to '" + relative +
                                        "', outside the model's folder (pass --allow-outside-paths to allow it)"});
    return full;
}

Model load_model(const std::filesystem::path& path, float crease_angle, Warnings* warnings, bool allow_outside_paths) {
    const std::string ext = lower_extension(path);
    if (ext == ".obj") return load_obj_model(path, crease_angle, warnings, allow_outside_paths);
    if (ext == ".gltf" || ext == ".glb") return detail::load_gltf(path, warnings, allow_outside_paths);
    if (ext == ".dae" || ext == ".ply" || ext == ".stl") {
        require_file(path);
        return detail::load_assimp(path, crease_angle, warnings, allow_outside_paths);
    }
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
