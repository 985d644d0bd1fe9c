// libFuzzer targets for every loader (docs/testing.md#fuzzing). One source, the target chosen by
// SHADE_FUZZ_TARGET at build time. An input must load or throw InputError; anything else (a
// crash, a sanitizer report, another exception, a hang) is a bug. Built two ways: with clang and
// -fsanitize=fuzzer for fuzzing (CMake option SHADE_FUZZ), and with replay_main.cpp under
// ASan/UBSan so CTest replays the committed corpus on every `make test`.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "shade/io.h"

namespace {
// Loaders that read files get the input through a private temporary file.
std::filesystem::path scratch(const char* ext) {
    return std::filesystem::temp_directory_path() / ("shade_fuzz_" + std::to_string(::getpid()) + ext);
}
void load_file(const std::uint8_t* data, std::size_t size, const char* ext) {
    const std::filesystem::path p = scratch(ext);
    {
        std::ofstream out(p, std::ios::binary);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        shade::load_model(p);
    } catch (const shade::InputError&) {
    }
    std::filesystem::remove(p);
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::string target = SHADE_FUZZ_TARGET;
    try {
        if (target == "scene") {
            shade::RenderOptions o;
            const shade::Scene s = shade::parse_scene(text, "fuzz.json", SHADE_FUZZ_DATA, o);
            if (!s.validate().empty()) __builtin_trap(); // a loaded scene must be valid
        } else if (target == "obj") {
            const shade::Model m = shade::parse_obj_model(text, "fuzz.obj", SHADE_FUZZ_DATA);
            for (const shade::Object& obj : m.objects)
                for (auto i : m.meshes[obj.mesh].indices)
                    if (i >= m.meshes[obj.mesh].positions.size()) __builtin_trap();
        } else if (target == "gltf") {
            load_file(data, size, size >= 4 && text.substr(0, 4) == "glTF" ? ".glb" : ".gltf");
        } else if (target == "ply") {
            load_file(data, size, ".ply");
        } else if (target == "stl") {
            load_file(data, size, ".stl");
        } else if (target == "dae") {
            load_file(data, size, ".dae");
        }
    } catch (const shade::InputError&) {
    }
    return 0;
}
