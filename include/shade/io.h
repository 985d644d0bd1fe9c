// Input and output: the JSON scene format, Wavefront OBJ meshes, and the image writers. Loaders
// build a `Scene` (and fill `RenderOptions` from a scene file's settings); writers take a
// `Film`. Bad input throws `InputError` with every diagnostic of the file; write failures
// throw `IoError`. docs/scene-format.md documents every field.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "shade/error.h"
#include "shade/image.h"
#include "shade/options.h"
#include "shade/scene.h"

namespace shade {

/// Warnings a loader reports without failing (ignored OBJ statements...).
using Warnings = std::vector<Diagnostic>;

/// Load a scene: a `.json` scene file, or a model file (`.obj`) given directly, which gets a
/// camera framing it, a default light rig and the default material (docs/cli.md). Settings in
/// the file's `image` and `render` blocks are written into `options`.
Scene load_scene(const std::filesystem::path& path, RenderOptions& options, Warnings* warnings = nullptr);

/// Parse a JSON scene held in memory; `name` is used in diagnostics and relative mesh paths
/// resolve against `base_dir`.
Scene parse_scene(std::string_view text, const std::string& name, const std::filesystem::path& base_dir,
                  RenderOptions& options, Warnings* warnings = nullptr);

/// Load a Wavefront OBJ file as one mesh. `vn` normals are used per face-vertex as given;
/// missing ones are generated with `crease_angle` (radians). Polygons are fan-triangulated.
/// Unparsable or non-finite numbers, index 0 and out-of-range indices are errors.
Mesh load_obj(const std::filesystem::path& path, float crease_angle = kDefaultCreaseAngle,
              Warnings* warnings = nullptr);
/// The same, from text in memory.
Mesh parse_obj(std::string_view text, const std::string& name, float crease_angle = kDefaultCreaseAngle,
               Warnings* warnings = nullptr);

/// Write `film` to `path`, the format chosen by extension: `.png` (8-bit sRGB through the
/// sensor), `.pfm` and `.exr` (linear float radiance, no tone mapping or clamping). The file
/// appears atomically (written to a temporary file in the same folder, then renamed).
void write_image(const Film& film, const std::filesystem::path& path, const SensorSettings& sensor);

/// The extensions `write_image` accepts.
inline constexpr std::string_view kImageExtensions[] = {".png", ".pfm", ".exr"};

/// Read a PFM file (colour "PF" or greyscale "Pf", either byte order) into a film, top row first.
Film read_pfm(const std::filesystem::path& path);
/// Read an RGB(A) float EXR file into a film.
Film read_exr(const std::filesystem::path& path);

/// Read an equirectangular environment image: Radiance `.hdr` (RGBE, via stb_image) or OpenEXR
/// `.exr` (any compression OpenEXR reads, DWAA/DWAB included; half or float). Images larger
/// than 32768 x 16384 are refused before any pixel is allocated.
EnvironmentImage load_environment_image(const std::filesystem::path& path);

/// Read a whole file; throws InputError naming it when it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

} // namespace shade
