// load_model: one entry for every model format, chosen by extension.
#include "model_loaders.h"

namespace shade {

Model load_model(const std::filesystem::path& path, float crease_angle, Warnings* warnings) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".obj") return load_obj_model(path, crease_angle, warnings);
    if (ext == ".gltf" || ext == ".glb") return detail::load_gltf(path, warnings);
    if (ext == ".dae" || ext == ".ply" || ext == ".stl") {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec))
            throw InputError(Diagnostic{path.string(), 0, 0, "cannot open file (does it exist and is it readable?)"});
        return detail::load_assimp(path, crease_angle, warnings);
    }
    throw InputError(Diagnostic{path.string(), 0, 0, "unknown model format '" + ext + "' (expected .obj, .gltf, .glb, .dae, .ply or .stl)"});
}

} // namespace shade
