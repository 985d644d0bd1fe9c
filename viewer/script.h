// Scripted sessions of the viewer (`shade view --script FILE`, docs/viewer.md#scripts): one UI
// action a line, for tests and for pictures taken without a person.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace shade::view {

struct Action {
    std::string name;              ///< "set", "wait-frames", "screenshot", ...
    std::vector<std::string> args; ///< the words after it ("set" keeps its value whole)
    int line = 0;
};

/// Every action name and how many arguments it takes (-1: one or more).
struct ActionSpec {
    const char* name;
    int min_args, max_args;
    const char* help;
};
inline constexpr ActionSpec kActions[] = {
    {"set", 2, 2, "set PATH VALUE: change a scene field (as shade render --set PATH=VALUE)"},
    {"unset", 1, 1, "unset PATH: drop the edits of PATH and below"},
    {"orbit", 2, 2, "orbit YAW PITCH: turn the camera about look_at, degrees"},
    {"pan", 2, 2, "pan DX DY: move the camera sideways, pixels"},
    {"drag-light", 3, 3, "drag-light I DX DY: drag light I's handle by (DX, DY) pixels of the picture"},
    {"zoom", 1, 1, "zoom STEPS: towards look_at (mouse-wheel steps; negative: away)"},
    {"frame", 0, 0, "frame: fit the scene in the view"},
    {"reset-camera", 0, 0, "reset-camera: the file's camera"},
    {"term", 2, 2, "term emission|ambient|diffuse|specular on|off"},
    {"view", 1, 2, "view picture|normal|ndotl|... [LIGHT]: what the window shows"},
    {"probe", 2, 2, "probe X Y: print the pixel probe at picture pixel (X, Y) on stdout"},
    {"wait-frames", 1, 1, "wait-frames N: let N window frames pass"},
    {"wait-converged", 0, 0, "wait-converged: until the final picture of the last change is shown"},
    {"wait-reload", 0, 0, "wait-reload: until the scene file changes on disk and is read again"},
    {"screenshot", 1, 1,
     "screenshot OUT.png: the picture as the window shows it (without the handles), read back from the window"},
    {"screenshot-window", 1, 1, "screenshot-window OUT.png: the whole window, panels included"},
    {"save-image", 1, 1, "save-image OUT: the picture's film in any format shade writes"},
    {"save-scene", 1, 1, "save-scene OUT.json: the edited scene"},
    {"quit", 0, 0, "quit"},
};

/// Reads a script; throws InputError (FILE:LINE:COL) for an unknown action or a wrong number of
/// arguments. Blank lines and lines starting with '#' are skipped.
std::vector<Action> read_script(const std::filesystem::path& path);

} // namespace shade::view
