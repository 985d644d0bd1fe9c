// The viewer's scene: the scene file's JSON, the user's edits as an ordered list of overrides on
// top of it (shade::SceneOverride, the same as `shade render --set`), and the Scene and
// RenderOptions the scene reader makes of the two. Every edit re-reads the scene through the
// reader, so its ranges and checks are the only ones: an edit it rejects is taken back and its
// message kept for the UI. The camera is the exception that keeps dragging cheap: it is set on
// the parsed scene directly and recorded as camera overrides for the next read and for saving.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shade/io.h"
#include "shade/scene.h"

namespace shade::view {

class Session {
  public:
    /// Reads `path` (a .json scene, or a model file, which gets the JSON of
    /// shade::model_scene_json) with `overrides` (the command line's); throws InputError.
    Session(std::filesystem::path path, std::vector<SceneOverride> overrides, bool allow_outside_paths);

    /// Sets field `path` to the JSON `value` (replacing an earlier edit of the same path in
    /// place) and re-reads the scene. On a reader error the edit is taken back, the error is kept
    /// in error() and false returned.
    bool set(const std::string& path, const std::string& value);
    /// Removes the edits of `path` and of every field below it, then re-reads.
    bool unset(const std::string& path);
    /// Replaces a whole array or object (`path`, e.g. "lights") by `value`, dropping the edits
    /// below it first (adding or removing a light).
    bool replace(const std::string& path, const std::string& value);

    /// Moves the camera without re-reading (recorded as the overrides camera.position, look_at,
    /// up and fov).
    void set_camera(const Camera& c);
    /// The camera of the file and the command line, without the viewer's camera edits.
    Camera file_camera() const { return m_file_camera; }
    /// Drops the camera edits.
    void reset_camera();

    /// Re-reads the file when it changed on disk; true when it did and the new one was read.
    bool reload_if_changed();

    const Scene& scene() const { return *m_scene; }
    std::shared_ptr<const Scene> shared_scene() const { return m_scene; }
    const Camera& camera() const { return m_camera; }
    const RenderOptions& options() const { return m_options; }
    /// The document with every edit applied, as the reader saw it last.
    const nlohmann::json& document() const { return m_document; }
    const std::vector<SceneOverride>& overrides() const { return m_overrides; }
    /// The last reader error (one line per diagnostic), empty after a successful read.
    const std::string& error() const { return m_error; }
    /// Counts successful reads: a change of the scene or options other than the camera.
    std::uint64_t version() const { return m_version; }
    const std::filesystem::path& path() const { return m_path; }
    bool is_model() const { return m_is_model; }

    /// The scene as JSON with every edit (camera included) applied, for a file at `out`: what
    /// "save scene" writes. A model given directly gets its mesh path relative to `out`'s folder.
    std::string saved_json(const std::filesystem::path& out) const;

  private:
    // Parses m_text with the overrides; false (and m_error) on failure, the last state kept.
    bool read(bool rethrow = false);
    std::vector<SceneOverride> all_overrides() const;

    ModelCache m_models; // model files are not read again on every edit
    std::filesystem::path m_path;
    bool m_is_model = false, m_allow_outside = false;
    std::string m_text; // the scene file's JSON (or the model's scene JSON)
    std::filesystem::file_time_type m_mtime{};
    std::vector<SceneOverride> m_overrides;
    std::shared_ptr<const Scene> m_scene;
    Camera m_camera, m_file_camera;
    bool m_camera_edited = false;
    RenderOptions m_options;
    nlohmann::json m_document;
    std::string m_error;
    std::uint64_t m_version = 0;
};

/// A float as JSON text that reads back to the same float.
std::string json_number(double x);
/// [x, y, z] (a point, direction or colour) as JSON.
std::string json_vec3(Vec3 v);

} // namespace shade::view
