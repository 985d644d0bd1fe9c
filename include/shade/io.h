// Input and output: the JSON scene format, Wavefront OBJ meshes, and the image writers. Loaders
// build a `Scene` (and fill `RenderOptions` from a scene file's settings); writers take a
// `Film`. Bad input throws `InputError` with every diagnostic of the file; write failures
// throw `IoError`. docs/scene-format.md documents every field.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "shade/error.h"
#include "shade/image.h"
#include "shade/options.h"
#include "shade/scene.h"
#include "shade/texture.h"

namespace shade {

/// Warnings a loader reports without failing (ignored OBJ statements...).
using Warnings = std::vector<Diagnostic>;

/// One change to a scene file before it is read (the CLI's `--set` and `shade grid --vary`):
/// `path` names a field by its keys joined with dots, array items by index
/// ("materials.red.shininess", "lights.0.intensity", "render.shading"); `value` is JSON, and a
/// bare word that is not JSON counts as a string ("phong"). Missing objects on the way are created.
struct SceneOverride {
    std::string path;
    std::string value;
};

class ModelCache;

/// Load a scene: a `.json` scene file, or a model file (`.obj`) given directly, which gets a
/// camera framing it, a default light rig and the default material (docs/cli.md). Settings in
/// the file's `image` and `render` blocks are written into `options`.
Scene load_scene(const std::filesystem::path& path, RenderOptions& options, Warnings* warnings = nullptr,
                 const std::vector<SceneOverride>& overrides = {}, ModelCache* models = nullptr);

/// Parse a JSON scene held in memory; `name` is used in diagnostics and relative mesh paths
/// resolve against `base_dir`. Model files of objects are loaded through `models` when given.
/// `document`, when given, receives the JSON text read (the overrides applied), as
/// scene_json_with_overrides gives it, also when the scene then fails to read.
Scene parse_scene(std::string_view text, const std::string& name, const std::filesystem::path& base_dir,
                  RenderOptions& options, Warnings* warnings = nullptr,
                  const std::vector<SceneOverride>& overrides = {}, ModelCache* models = nullptr,
                  std::string* document = nullptr);

/// The scene file `text` (named `name` in diagnostics) as JSON text with `overrides` applied,
/// as `parse_scene` would read it: what the viewer's "save scene" writes. Syntax errors and
/// overrides that do not fit the document throw InputError; the fields are not checked here.
std::string scene_json_with_overrides(std::string_view text, const std::string& name,
                                      const std::vector<SceneOverride>& overrides);

/// A JSON scene that renders the model file at `path` as `load_scene(path)` does: its camera
/// (or the framing one), the default light rig unless the model brings lights or emitters, and
/// one object `{"mesh": "<file name>"}`, so it reads back from a file in the model's folder.
std::string model_scene_json(const std::filesystem::path& path, bool allow_outside_paths = false);

/// Load a Wavefront OBJ file as one mesh. `vn` normals are used per face-vertex as given;
/// missing ones are generated with `crease_angle` (radians). Polygons are fan-triangulated.
/// Unparsable or non-finite numbers, index 0 and out-of-range indices are errors.
Mesh load_obj(const std::filesystem::path& path, float crease_angle = kDefaultCreaseAngle,
              Warnings* warnings = nullptr);
/// The same, from text in memory.
Mesh parse_obj(std::string_view text, const std::string& name, float crease_angle = kDefaultCreaseAngle,
               Warnings* warnings = nullptr);

/// How `write_image` stores a film, beyond what the extension says.
struct OutputOptions {
    int png_bits = 8;      ///< 8 or 16 bits per channel for PNG
    bool exr_half = false; ///< EXR channels as 16-bit half floats instead of 32-bit floats
    bool alpha = false;    ///< write the film's coverage as alpha (PNG, EXR) when it has one
    int jpeg_quality = 95; ///< 1..100
};

/// A model file's content in shade's terms: meshes, materials, objects placing them (their
/// `mesh` and `material` index the two vectors here), and the lights and cameras the file defines
/// (cameras in the file's order: glTF's node order, COLLADA's library order; `--camera N` picks).
struct Model {
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Object> objects;
    std::vector<Light> lights;
    std::vector<Camera> cameras;
};

/// The model file extensions `load_model` reads.
inline constexpr std::string_view kModelExtensions[] = {".obj", ".gltf", ".glb", ".dae", ".ply", ".stl"};

/// Load a model file by its extension (docs/models.md): OBJ/MTL, glTF 2.0 (.gltf, .glb),
/// COLLADA (.dae), PLY and STL.
/// Files a model refers to (OBJ material libraries, glTF buffers) must lie inside the model's
/// folder unless `allow_outside_paths`; one that escapes is an error naming it.
Model load_model(const std::filesystem::path& path, float crease_angle = kDefaultCreaseAngle,
                 Warnings* warnings = nullptr, bool allow_outside_paths = false);

/// Model files loaded once and kept, for a caller that reads the same scene again and again (the
/// viewer re-reads its scene on every edit): `load` is `load_model`, except that a file whose
/// size and modification time are unchanged since it was loaded with the same arguments is not
/// read again (its warnings are reported again). Files the model refers to (MTL, textures) are not
/// watched. Not thread-safe.
class ModelCache {
  public:
    Model load(const std::filesystem::path& path, float crease_angle, Warnings* warnings, bool allow_outside_paths);

  private:
    struct Entry {
        std::filesystem::file_time_type time;
        std::uintmax_t size = 0;
        Model model;
        Warnings warnings;
    };
    std::map<std::string, Entry> m_entries;
};

/// `base_dir / relative` when it lies inside `base_dir` (or `allow_outside`); otherwise throws
/// InputError naming `referrer` and the path.
std::filesystem::path resolve_reference(const std::filesystem::path& base_dir, const std::string& relative,
                                        bool allow_outside, const std::string& referrer);

/// Where a file that a model refers to (a texture, a material library, a buffer) is read from:
/// `base_dir / reference` (backslashes read as slashes) when it exists and lies inside
/// `base_dir` (or `allow_outside`); else, when the reference is a path, the file of its base
/// name in `base_dir` (exporters write the author's absolute paths). Returns nothing when
/// neither is there. `*note` says what was not found or was outside the folder, and which file
/// was used instead; it stays empty when the reference was found as written.
std::optional<std::filesystem::path> find_reference(const std::filesystem::path& base_dir, std::string reference,
                                                    bool allow_outside, const std::string& referrer, std::string* note);

/// An OBJ file with its MTL materials: one mesh and object per material it uses (in order of
/// first use). MTL colours and illumination models map to shade's material as
/// docs/models.md#mtl tables; a missing library or material is a warning and the default.
Model load_obj_model(const std::filesystem::path& path, float crease_angle = kDefaultCreaseAngle,
                     Warnings* warnings = nullptr, bool allow_outside_paths = false);
/// The same, from text in memory; `mtllib` files resolve against `base_dir`.
Model parse_obj_model(std::string_view text, const std::string& name, const std::filesystem::path& base_dir,
                      float crease_angle = kDefaultCreaseAngle, Warnings* warnings = nullptr,
                      bool allow_outside_paths = false);

/// Whether `path` can be written as an output, checked before the work that makes it: its folder
/// exists and is writable, and `path` is absent, a regular file or a symbolic link (never a
/// folder, device, FIFO or socket). Throws IoError saying which.
void check_output_path(const std::filesystem::path& path);

/// The one writer of every output file (docs/cli.md#output-files): `bytes` go to a temporary file
/// created exclusively (O_EXCL, O_NOFOLLOW) under an unpredictable name in `path`'s folder, which
/// is then renamed over `path` (check_output_path holds before and after). On failure nothing is
/// left behind and the old file, if any, is untouched. Throws IoError.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Several files all or nothing: every temporary file is written completely before the first is
/// renamed; a failure while writing leaves none of them (and no temporary file) behind.
void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files);

/// Removes the temporary files of writes in progress. Async-signal-safe: for a SIGTERM, SIGINT
/// or SIGHUP handler, which then ends the process.
void remove_partial_outputs() noexcept;

/// The bytes `write_image` would write to `path` (the format by its extension).
std::string encode_image(const Film& film, const std::filesystem::path& path, const SensorSettings& sensor,
                         const OutputOptions& output = {});

/// The bytes `write_display_image` would write to `path` (.png or .jpg).
std::string encode_display_image(const DisplayImage& image, const std::filesystem::path& path,
                                 const OutputOptions& output = {}, bool dither = true);

/// Write `film` to `path`, the format chosen by extension: `.png` (8 or 16-bit sRGB through the
/// sensor, optional alpha), `.jpg`/`.jpeg` (8-bit sRGB through the sensor), and the linear HDR
/// formats `.exr` (float or half, optional premultiplied alpha), `.hdr` (Radiance RGBE) and
/// `.pfm` (float), which take the radiance untouched: no exposure, tone mapping or clamping.
/// The file appears atomically (write_file_atomic).
void write_image(const Film& film, const std::filesystem::path& path, const SensorSettings& sensor,
                 const OutputOptions& output = {});

/// Write a display image (already through the sensor) as `.png` (8 or 16 bits) or `.jpg`,
/// atomically.
void write_display_image(const DisplayImage& image, const std::filesystem::path& path, const OutputOptions& output = {},
                         bool dither = true);

/// The extensions `write_image` accepts.
inline constexpr std::string_view kImageExtensions[] = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".pfm"};
/// The extensions `write_display_image` accepts.
inline constexpr std::string_view kDisplayImageExtensions[] = {".png", ".jpg", ".jpeg"};

/// The bytes of a value image (debug views, the path tracer's variance) as a raw file, by the
/// extension of `path`: `.exr` (R, G, B float32), `.pfm` (float) or `.hdr` (RGBE, which holds no
/// negative values: they become 0). The stored values are written as they are (premultiplied by
/// coverage, no coverage channel), a one-channel image grey (R = G = B). A value image has no
/// display format: other extensions are an IoError (show it with aov_display_image first).
std::string encode_value_image(const ValueImage& image, const std::filesystem::path& path);

/// One layer of a multi-layer EXR: a film's radiance or a value image's values.
struct ExrLayer {
    using Image = std::variant<const Film*, const ValueImage*>;
    std::string name;
    Image image;
};

/// Write several images of the same size as the layers of one OpenEXR file: channels
/// "<name>.R", "<name>.G", "<name>.B" (32-bit float; a one-channel value image grey), the values
/// as stored (a film's premultiplied radiance, no alpha), atomically.
void write_exr_layers(const std::vector<ExrLayer>& layers, const std::filesystem::path& path);

/// Whether an extension names a linear HDR format (.exr, .hdr, .pfm).
bool is_hdr_extension(const std::filesystem::path& path);

/// Read any image `write_image` writes. HDR formats give a film (linear radiance); PNG and JPEG
/// a display image of their stored values (sRGB-encoded, code / 255 or / 65535, not linearised).
/// Alpha is dropped.
std::variant<Film, DisplayImage> read_image(const std::filesystem::path& path);

/// Read a PFM file (colour "PF" or greyscale "Pf", either byte order) into a film, top row first.
Film read_pfm(const std::filesystem::path& path);
/// Read an RGB(A) float EXR file into a film.
Film read_exr(const std::filesystem::path& path);

/// Read an equirectangular environment image: Radiance `.hdr` (RGBE, shade's own bounds-checked
/// decoder: a truncated file is an error) or OpenEXR
/// `.exr` (any compression OpenEXR reads, DWAA/DWAB included; half or float). Images larger
/// than 32768 x 16384 are refused before any pixel is allocated.
EnvironmentImage load_environment_image(const std::filesystem::path& path);

/// Textures over this many texels (4096 x 4096) are downsampled by a power of two, with a warning.
inline constexpr long long kMaxTextureTexels = 1ll << 24;
/// Textures over this many texels (8192 x 8192), or over 16384 on a side, are not decoded.
inline constexpr long long kMaxDecodedTexels = 1ll << 26;

/// Read a texture image (PNG, JPEG, TGA, BMP, ... through stb_image): colour images (`srgb`) are
/// decoded from sRGB to linear, data images are not. Images over `kMaxDecodedTexels` are
/// refused before decoding; those over `kMaxTextureTexels` are box-filtered down (by 2, 4, ...)
/// until they fit, with a warning. A texture that cannot be read (missing, not a regular file,
/// undecodable, too large) is a warning and a visible fallback (a magenta and black
/// checkerboard), not a failure.
std::shared_ptr<const Texture> load_texture(const std::filesystem::path& path, bool srgb, Wrap wrap_u, Wrap wrap_v,
                                            Warnings* warnings);
/// The visible stand-in for a texture that cannot be read: an 8 x 8 magenta and black checkerboard.
std::shared_ptr<const Texture> fallback_texture();
/// The same from encoded bytes in memory (glTF buffer views and data URIs); `name` for messages.
std::shared_ptr<const Texture> decode_texture(const unsigned char* data, std::size_t size, const std::string& name,
                                              bool srgb, Wrap wrap_u, Wrap wrap_v, Warnings* warnings);

/// The extension of `path`, lowercased (".png"): what picks a file's format.
std::string lower_extension(const std::filesystem::path& path);

/// Throws InputError naming `path` unless it is a regular file (a FIFO, device, socket or
/// directory is refused with what it is).
void require_file(const std::filesystem::path& path);

/// The largest input file shade reads (4 GiB); a larger one is refused before it is read.
inline constexpr unsigned long long kMaxInputFileBytes = 4ull << 30;

/// Read a whole file, only if it is a regular file (checked on the opened descriptor, so a
/// FIFO, device or directory never blocks or streams forever); throws InputError naming it
/// when it cannot be read or is larger than `kMaxInputFileBytes`. Every input goes through here.
std::string read_file_bytes(const std::filesystem::path& path);

/// The same (the bytes of a text file, unchanged).
std::string read_text_file(const std::filesystem::path& path);

/// A regular file's bytes, memory-mapped read-only (read into memory where mapping fails), for
/// the large inputs the loaders parse in place. Errors as read_text_file.
class MappedFile {
  public:
    explicit MappedFile(const std::filesystem::path& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    std::string_view view() const;

  private:
    void* map_ = nullptr;
    std::size_t size_ = 0;
    std::string fallback_;
};

} // namespace shade
