// `shade view` (the shade-view executable, which `shade view` runs): a window showing shade's own
// film, developed by shade's sensor and drawn as a texture, with Dear ImGui panels for every
// field of the scene and the render settings, camera controls, term switches, debug views and a
// pixel probe. Edits go through the scene reader (session.h); rendering runs on a worker thread
// that is cancelled when anything changes (worker.h); the UI never waits for a frame.
// docs/viewer.md describes the controls and the script format.
#include <GL/gl.h>
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "camera.h"
#include "imgui.h"
#include "imgui_impl_glfw.h"
#include "imgui_impl_opengl3.h"
#include "imgui_stdlib.h"
#include "script.h"
#include "session.h"
#include "shade/io.h"
#include "shade/version.h"
#include "worker.h"

namespace {

using namespace shade;
using namespace shade::view;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kPanelWidth = 400, kStatusHeight = 22;
constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2;

// ---- reading the document ------------------------------------------------------------------

const json* member(const json& obj, const char* key) {
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}
float num(const json& obj, const char* key, float fallback) {
    const json* v = member(obj, key);
    return v && v->is_number() ? v->get<float>() : fallback;
}
// A colour or vector: [x, y, z], or one number for all three (a grey).
Vec3 vec3(const json& obj, const char* key, Vec3 fallback) {
    const json* v = member(obj, key);
    if (v && v->is_number()) return Vec3{1, 1, 1} * v->get<float>();
    if (v && v->is_array() && v->size() == 3 && (*v)[0].is_number() && (*v)[1].is_number() && (*v)[2].is_number())
        return {(*v)[0].get<float>(), (*v)[1].get<float>(), (*v)[2].get<float>()};
    return fallback;
}
std::string str(const json& obj, const char* key, const std::string& fallback) {
    const json* v = member(obj, key);
    return v && v->is_string() ? v->get<std::string>() : fallback;
}

template <std::size_t N>
bool combo(const char* label, const std::string& current, const std::string_view (&names)[N], std::string& chosen) {
    bool changed = false;
    if (ImGui::BeginCombo(label, current.c_str())) {
        for (auto n : names) {
            const std::string s(n);
            if (ImGui::Selectable(s.c_str(), s == current) && s != current) chosen = s, changed = true;
        }
        ImGui::EndCombo();
    }
    return changed;
}

// ---- the application -----------------------------------------------------------------------

class Viewer {
  public:
    Viewer(GLFWwindow* w, Session& s, std::vector<Action> script)
        : m_window(w), m_session(s), m_script(std::move(script)), m_scripted(!m_script.empty()) {
        m_view.keep_refining = !m_scripted; // a person watches it refine; a script waits for spp
        const std::string stem = (s.path().parent_path() / s.path().stem()).string();
        m_image_path = stem + ".view.png";
        m_scene_path = stem + ".edited.json";
        glGenTextures(1, &m_texture);
        submit();
    }
    ~Viewer() { glDeleteTextures(1, &m_texture); }

    int run() {
        auto last_reload_check = Clock::now();
        while (!glfwWindowShouldClose(m_window) && !m_quit) {
            if (m_scripted) // a frame every few ms: the worker, Mesa and Xvfb need the cores more
                glfwWaitEventsTimeout(0.004);
            else
                glfwWaitEventsTimeout(m_busy ? 1.0 / 60 : 0.25); // busy: look for frames 60 times a second
            if (Clock::now() - last_reload_check > std::chrono::seconds(1)) {
                last_reload_check = Clock::now();
                if (m_session.reload_if_changed()) {
                    ++m_reloads;
                    m_message = "reloaded " + m_session.path().filename().string();
                    submit();
                }
            }
            take_frame();
            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            if (m_scripted)
                step_script();
            else
                controls();
            draw_picture();
            panels();
            ImGui::Render();
            int fw, fh;
            glfwGetFramebufferSize(m_window, &fw, &fh);
            glViewport(0, 0, fw, fh);
            glClearColor(0.12f, 0.12f, 0.13f, 1);
            glClear(GL_COLOR_BUFFER_BIT);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            if (!m_screenshot.empty()) write_screenshot(fw, fh);
            glfwSwapBuffers(m_window);
            ++m_frames_drawn;
        }
        return m_exit_code;
    }

  private:
    // -- rendering --
    void submit(bool sensor_only = false) {
        Job j;
        j.scene = m_session.shared_scene();
        j.options = m_session.options();
        j.terms = m_terms;
        j.view = m_view;
        j.sensor_only = sensor_only;
        m_worker.submit(std::move(j));
        m_busy = true;
    }

    void take_frame() {
        std::optional<Frame> f = m_worker.take();
        if (!f) return;
        m_frame = std::move(*f);
        if (!m_frame.rgb.empty()) {
            glBindTexture(GL_TEXTURE_2D, m_texture);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, m_frame.width, m_frame.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                         m_frame.rgb.data());
            m_has_texture = true;
        }
        m_busy = !(m_frame.final && m_frame.generation == m_worker.generation());
    }
    bool converged() const { return m_frame.final && m_frame.generation == m_worker.generation(); }

    int picture_width() const { return m_session.options().width; }
    int picture_height() const { return m_session.options().height; }

    void draw_picture() {
        ImDrawList* dl = ImGui::GetBackgroundDrawList();
        const float w = static_cast<float>(picture_width()), h = static_cast<float>(picture_height());
        if (m_has_texture)
            dl->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(m_texture)), ImVec2(0, 0),
                         ImVec2(w, h));
        // the status line: renderer, time or samples, triangles, resolution
        char buf[256];
        const char* state = converged() ? "" : "  (rendering)";
        if (m_frame.target > 0)
            std::snprintf(buf, sizeof buf, "%s  %d/%d spp  %.1f ms/pass  %zu triangles  %dx%d%s", m_frame.what.c_str(),
                          m_frame.samples, m_frame.target, m_frame.ms, m_session.scene().triangle_count(),
                          picture_width(), picture_height(), state);
        else
            std::snprintf(buf, sizeof buf, "%s  %.1f ms  %zu triangles  %dx%d%s", m_frame.what.c_str(), m_frame.ms,
                          m_session.scene().triangle_count(), picture_width(), picture_height(), state);
        dl->AddText(ImVec2(6, h + 4), IM_COL32(230, 230, 230, 255), buf);
        // the overlays (light handles, probe marker) are not part of the picture a screenshot takes
        if (!m_screenshot.empty() && !m_screenshot_window) return;
        if (m_handles)
            for (const auto& [i, at] : light_handles()) {
                const bool hot = static_cast<int>(i) == m_drag_light;
                dl->AddCircle(ImVec2(at.x, at.y), 7, IM_COL32(255, 220, 60, 255), 16, hot ? 3.0f : 1.5f);
                dl->AddText(ImVec2(at.x + 9, at.y - 7), IM_COL32(255, 220, 60, 255), std::to_string(i).c_str());
            }
        if (!m_view.probe) return;
        // the pixel probe: under the mouse, or where a script's `probe` put it; shown below the picture
        const ImVec2 p = ImGui::GetIO().MousePos;
        if (!m_scripted && !ImGui::GetIO().WantCaptureMouse && p.x >= 0 && p.y >= 0 && p.x < w && p.y < h)
            m_probe_x = static_cast<int>(p.x), m_probe_y = static_cast<int>(p.y);
        if (m_probe_x < 0) return;
        dl->AddText(ImVec2(6, h + 4 + kStatusHeight), IM_COL32(230, 230, 230, 255),
                    probe_text(m_probe_x, m_probe_y).c_str());
        dl->AddRect(ImVec2(m_probe_x - 3.0f, m_probe_y - 3.0f), ImVec2(m_probe_x + 4.0f, m_probe_y + 4.0f),
                    IM_COL32(255, 255, 0, 255));
    }

    // -- screenshots: read back what the window shows --
    void write_screenshot(int fw, int fh) {
        int x = 0, y = 0, w = fw, h = fh;
        if (!m_screenshot_window) {
            w = std::min(picture_width(), fw);
            h = std::min(picture_height(), fh);
            y = fh - h; // GL rows start at the bottom
        }
        std::vector<std::uint8_t> bytes(static_cast<std::size_t>(w) * h * 3);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadBuffer(GL_BACK);
        glReadPixels(x, y, w, h, GL_RGB, GL_UNSIGNED_BYTE, bytes.data());
        DisplayImage img;
        img.width = w;
        img.height = h;
        img.values.resize(bytes.size());
        for (int row = 0; row < h; ++row) // flip to row 0 at the top
            for (int i = 0; i < w * 3; ++i)
                img.values[static_cast<std::size_t>(row) * w * 3 + i] =
                    bytes[static_cast<std::size_t>(h - 1 - row) * w * 3 + i] / 255.0f;
        try {
            write_display_image(img, m_screenshot, {}, false);
            std::printf("screenshot %dx%d -> %s\n", w, h, m_screenshot.c_str());
        } catch (const std::exception& e) {
            fail(std::string(e.what()));
        }
        m_screenshot.clear();
    }

    // -- edits --
    void edit(const std::string& path, const std::string& value) {
        const bool sensor =
            path == "render.exposure" || path == "render.tonemap" || path == "render.white" || path == "render.dither";
        if (m_session.set(path, value)) {
            submit(sensor);
        } else if (m_scripted) {
            std::cerr << "shade: error: set " << path << " " << value << ": " << m_session.error() << "\n";
        }
    }
    void edit_json(const std::string& path, const json& value) { edit(path, value.dump()); }
    void edit_vec(const std::string& path, Vec3 v) { edit(path, json_vec3(v)); }
    void replace(const std::string& path, const json& value) {
        if (m_session.replace(path, value.dump())) submit();
    }
    void move_camera(const Camera& c) {
        m_session.set_camera(c);
        submit();
    }
    void set_view(View v) {
        if (v == m_view) return;
        m_view = v;
        submit();
    }

    // -- light handles: point and spot lights of the scene file, dragged across the picture --
    std::vector<std::pair<std::size_t, Vec2>> light_handles() const {
        std::vector<std::pair<std::size_t, Vec2>> out;
        const Scene& s = m_session.scene();
        const json& doc = m_session.document();
        const std::size_t in_file = member(doc, "lights") && doc["lights"].is_array() ? doc["lights"].size() : 0;
        for (std::size_t i = 0; i < std::min(in_file, s.lights.size()); ++i)
            std::visit(
                [&](const auto& l) {
                    if constexpr (requires { l.position; })
                        if (auto at =
                                project(m_session.camera(), l.position, picture_width(), picture_height(), s.bounds()))
                            out.push_back({i, *at});
                },
                s.lights[i]);
        return out;
    }
    void drag_light(std::size_t i, float dx, float dy) {
        const Scene& s = m_session.scene();
        if (i >= s.lights.size()) throw std::invalid_argument("no light " + std::to_string(i));
        std::visit(
            [&](const auto& l) {
                if constexpr (requires { l.position; })
                    edit_vec("lights." + std::to_string(i) + ".position",
                             drag_point(m_session.camera(), l.position, dx, dy, picture_height()));
                else
                    throw std::invalid_argument("light " + std::to_string(i) + " has no position");
            },
            s.lights[i]);
    }

    // -- mouse and keys (not in scripts) --
    void controls() {
        ImGuiIO& io = ImGui::GetIO();
        const Camera c = m_session.camera();
        const bool over_picture = io.MousePos.x >= 0 && io.MousePos.x < picture_width() && io.MousePos.y >= 0 &&
                                  io.MousePos.y < picture_height();
        if (!ImGui::IsMouseDown(0)) m_drag_light = -1;
        if (!io.WantCaptureMouse && over_picture && m_handles && ImGui::IsMouseClicked(0))
            for (const auto& [i, at] : light_handles())
                if (std::abs(at.x - io.MousePos.x) < 8 && std::abs(at.y - io.MousePos.y) < 8)
                    m_drag_light = static_cast<int>(i);
        if (m_drag_light >= 0) {
            if (io.MouseDelta.x != 0 || io.MouseDelta.y != 0)
                drag_light(static_cast<std::size_t>(m_drag_light), io.MouseDelta.x, io.MouseDelta.y);
        } else if (!io.WantCaptureMouse && over_picture) {
            const ImVec2 d = io.MouseDelta;
            const bool shift = io.KeyShift;
            if (ImGui::IsMouseDown(0) && !shift && (d.x != 0 || d.y != 0))
                move_camera(orbit(c, radians(d.x * 0.4f), radians(d.y * 0.4f)));
            else if ((ImGui::IsMouseDown(2) || ImGui::IsMouseDown(1) || (ImGui::IsMouseDown(0) && shift)) &&
                     (d.x != 0 || d.y != 0))
                move_camera(pan(c, d.x, d.y, picture_height()));
            if (io.MouseWheel != 0) move_camera(zoom(c, io.MouseWheel));
        }
        if (io.WantCaptureKeyboard) return;
        const auto key = [&](int k) { return glfwGetKey(m_window, k) == GLFW_PRESS; };
        const float dt = std::min(io.DeltaTime, 0.1f);
        const Bounds3 b = m_session.scene().bounds();
        const float speed = std::max(length(b.hi - b.lo), 1e-3f) * 0.4f * dt * (io.KeyShift ? 4.0f : 1.0f);
        const CameraFrame f = frame_of(c);
        Vec3 move{0, 0, 0};
        if (key(GLFW_KEY_W)) move = move + f.forward;
        if (key(GLFW_KEY_S)) move = move - f.forward;
        if (key(GLFW_KEY_D)) move = move + f.right;
        if (key(GLFW_KEY_A)) move = move - f.right;
        if (key(GLFW_KEY_E)) move = move + f.up;
        if (key(GLFW_KEY_Q)) move = move - f.up;
        if (length(move) > 0) {
            Camera n = c;
            n.position = n.position + move * speed;
            n.look_at = n.look_at + move * speed;
            move_camera(n);
        }
        if (ImGui::IsKeyPressed(GLFW_KEY_F, false)) move_camera(fit(c, b));
        if (ImGui::IsKeyPressed(GLFW_KEY_R, false)) {
            m_session.reset_camera();
            submit();
        }
    }

    // -- the pixel probe: radiance and every term under the mouse --
    std::string probe_text(int x, int y) const {
        if (m_frame.width != picture_width() || x < 0 || y < 0 || x >= picture_width() || y >= picture_height())
            return "(no full-resolution frame yet)";
        std::string out;
        char buf[160];
        const auto at = [&](const Film& f) {
            const std::size_t i = static_cast<std::size_t>(y) * f.width + x;
            const float a = f.alpha.empty() ? 1.0f : f.alpha[i];
            return std::pair(a > 0 ? f.pixels[i] / a : Rgb{0, 0, 0}, a);
        };
        if (m_frame.film.width == m_frame.width) {
            const auto [radiance, alpha] = at(m_frame.film);
            std::snprintf(buf, sizeof buf, "pixel (%d, %d)  coverage %.3g\n%-20s %.5g %.5g %.5g\n", x, y, alpha,
                          "radiance", radiance.x, radiance.y, radiance.z);
        } else { // a value debug view: display values, no radiance
            std::snprintf(buf, sizeof buf, "pixel (%d, %d)\n", x, y);
        }
        out += buf;
        // one line a view; the per-light views ("ndotl.light0", ...) one line for all lights
        std::string line_name;
        for (const AovImage& a : m_frame.probe) {
            // a term's radiance or a view's values, over the pixel's covered samples
            std::vector<float> v;
            if (const Film* f = std::get_if<Film>(&a.image)) {
                if (f->width != m_frame.width) continue;
                const auto [c, cov] = at(*f);
                if (cov <= 0) continue;
                v = {c.x, c.y, c.z};
            } else {
                const ValueImage& img = std::get<ValueImage>(a.image);
                const std::size_t i = static_cast<std::size_t>(y) * img.width + x;
                if (img.width != m_frame.width || img.covered(i) <= 0) continue;
                for (int c = 0; c < img.channel_count(); ++c) v.push_back(img.mean(i, c));
            }
            const auto dot = a.name.find(".light");
            const std::string base = a.name.substr(0, dot);
            if (base != line_name) {
                if (!line_name.empty()) out += "\n";
                std::snprintf(buf, sizeof buf, "%-20s", (base + (dot == std::string::npos ? "" : " (lights)")).c_str());
                out += buf;
                line_name = base;
            }
            for (float value : v) {
                std::snprintf(buf, sizeof buf, " %.5g", value);
                out += buf;
            }
        }
        if (!line_name.empty()) out += "\n";
        if (m_frame.probe.empty()) out += "(terms: rendering)\n";
        return out;
    }
    // -- scripts --
    void fail(const std::string& message) {
        std::cerr << "shade: error: " << message << "\n";
        m_exit_code = kExitFailure;
        m_quit = true;
    }

    void step_script() {
        if (m_wait_frames > 0) {
            --m_wait_frames;
            return;
        }
        if (m_wait_reload) {
            if (m_reloads == m_reloads_before) {
                if (Clock::now() - m_wait_start > std::chrono::seconds(60)) fail("wait-reload: timed out");
                return;
            }
            m_wait_reload = false;
        }
        if (m_wait_converged) {
            if (!converged()) {
                if (Clock::now() - m_wait_start > std::chrono::seconds(300)) fail("wait-converged: timed out");
                return;
            }
            m_wait_converged = false;
        }
        while (m_next < m_script.size() && m_screenshot.empty()) {
            const Action& a = m_script[m_next++];
            const auto f = [&](std::size_t i) { return std::stof(a.args[i]); };
            try {
                if (a.name == "set") {
                    edit(a.args[0], a.args[1]);
                } else if (a.name == "unset") {
                    if (m_session.unset(a.args[0])) submit();
                } else if (a.name == "orbit") {
                    move_camera(orbit(m_session.camera(), radians(f(0)), radians(f(1))));
                } else if (a.name == "pan") {
                    move_camera(pan(m_session.camera(), f(0), f(1), picture_height()));
                } else if (a.name == "zoom") {
                    move_camera(zoom(m_session.camera(), f(0)));
                } else if (a.name == "drag-light") {
                    drag_light(std::stoul(a.args[0]), f(1), f(2));
                } else if (a.name == "frame") {
                    move_camera(fit(m_session.camera(), m_session.scene().bounds()));
                } else if (a.name == "reset-camera") {
                    m_session.reset_camera();
                    submit();
                } else if (a.name == "term") {
                    Terms t = m_terms;
                    const bool on = a.args[1] == "on";
                    if (a.args[1] != "on" && a.args[1] != "off") throw std::invalid_argument("expected on or off");
                    if (a.args[0] == "emission")
                        t.emission = on;
                    else if (a.args[0] == "ambient")
                        t.ambient = on;
                    else if (a.args[0] == "diffuse")
                        t.diffuse = on;
                    else if (a.args[0] == "specular")
                        t.specular = on;
                    else
                        throw std::invalid_argument("unknown term '" + a.args[0] + "'");
                    if (!(t == m_terms)) {
                        m_terms = t;
                        submit();
                    }
                } else if (a.name == "view") {
                    View v = m_view;
                    v.aov = a.args[0] == "picture" ? -1 : shade::find_name(a.args[0], kAovNames);
                    if (a.args[0] != "picture" && v.aov < 0)
                        throw std::invalid_argument("unknown view '" + a.args[0] + "'");
                    v.light = a.args.size() > 1 ? std::stoi(a.args[1]) : 0;
                    set_view(v);
                } else if (a.name == "probe") {
                    View v = m_view;
                    v.probe = true;
                    set_view(v);
                    if (!converged()) { // come back once the terms are there
                        --m_next;
                        m_wait_converged = true;
                        m_wait_start = Clock::now();
                        return;
                    }
                    m_probe_x = std::stoi(a.args[0]), m_probe_y = std::stoi(a.args[1]);
                    std::printf("%s", probe_text(m_probe_x, m_probe_y).c_str());
                    std::fflush(stdout);
                } else if (a.name == "wait-frames") {
                    m_wait_frames = std::stoi(a.args[0]);
                    return;
                } else if (a.name == "wait-converged") {
                    m_wait_converged = true;
                    m_wait_start = Clock::now();
                    return;
                } else if (a.name == "wait-reload") {
                    m_wait_reload = true;
                    m_reloads_before = m_reloads;
                    m_wait_start = Clock::now();
                    return;
                } else if (a.name == "screenshot" || a.name == "screenshot-window") {
                    m_screenshot = a.args[0];
                    m_screenshot_window = a.name == "screenshot-window";
                } else if (a.name == "save-image") {
                    save_image(a.args[0]);
                } else if (a.name == "save-scene") {
                    save_scene(a.args[0]);
                } else if (a.name == "quit") {
                    m_quit = true;
                    return;
                }
            } catch (const std::logic_error& e) { // std::stof and friends, bad words
                fail("line " + std::to_string(a.line) + ": " + a.name + ": " + e.what());
                return;
            }
        }
        if (m_next >= m_script.size() && m_screenshot.empty()) m_quit = true;
    }

    // -- saving --
    void save_image(const std::string& path) {
        try {
            if (m_frame.width == 0) throw std::runtime_error("no picture yet");
            if (m_frame.values.width > 0) // a value debug view: its values as shown
                write_display_image(m_frame.values, path, {}, false);
            else
                write_image(m_frame.film, path, m_frame.sensor);
            m_message = "picture -> " + path;
            if (m_scripted) std::printf("%s\n", m_message.c_str());
        } catch (const std::exception& e) {
            m_message = std::string("save image: ") + e.what();
            if (m_scripted) fail(m_message);
        }
    }
    void save_scene(const std::string& path) {
        try {
            const std::string text = m_session.saved_json(path);
            const std::string tmp = path + ".tmp";
            {
                std::ofstream out(tmp, std::ios::binary);
                out << text;
                if (!out) throw std::runtime_error("cannot write " + tmp);
            }
            std::filesystem::rename(tmp, path);
            m_message = "scene -> " + path;
            if (m_scripted) std::printf("%s\n", m_message.c_str());
        } catch (const std::exception& e) {
            m_message = std::string("save scene: ") + e.what();
            if (m_scripted) fail(m_message);
        }
    }

    // -- panels --
    void color_field(const char* label, const std::string& path, Vec3 value, bool hdr = false) {
        float c[3] = {value.x, value.y, value.z};
        const ImGuiColorEditFlags flags = ImGuiColorEditFlags_Float | (hdr ? ImGuiColorEditFlags_HDR : 0);
        if (ImGui::ColorEdit3(label, c, flags)) edit_vec(path, {c[0], c[1], c[2]});
    }
    void vec_field(const char* label, const std::string& path, Vec3 value, float speed = 0.05f) {
        float c[3] = {value.x, value.y, value.z};
        if (ImGui::DragFloat3(label, c, speed)) edit_vec(path, {c[0], c[1], c[2]});
    }
    void number_field(const char* label, const std::string& path, float value, float lo, float hi, float speed = 0.01f,
                      bool log = false) {
        float v = value;
        if (ImGui::DragFloat(label, &v, speed, lo, hi, "%.4g", log ? ImGuiSliderFlags_Logarithmic : 0))
            edit(path, json_number(v));
    }

    void render_panel() {
        const json& doc = m_session.document();
        const json empty = json::object();
        const json& r = member(doc, "render") ? doc["render"] : empty;
        const RenderOptions& o = m_session.options();
        std::string chosen;
        if (combo("renderer", std::string(kRendererNames[static_cast<int>(o.renderer)]), kRendererNames, chosen))
            edit("render.renderer", chosen);
        if (combo("shading", std::string(kShadingNames[static_cast<int>(o.shading)]), kShadingNames, chosen))
            edit("render.shading", chosen);
        if (combo("lighting", std::string(kLightingNames[static_cast<int>(o.lighting)]), kLightingNames, chosen))
            edit("render.lighting", chosen);
        int spp = o.spp;
        if (ImGui::DragInt("spp", &spp, 0.2f, 1, max_spp(o.renderer))) edit("render.spp", std::to_string(spp));
        int depth = o.max_depth;
        if (ImGui::DragInt("max depth", &depth, 0.1f, 0, 64)) edit("render.max_depth", std::to_string(depth));
        if (combo("tone curve", std::string(kToneMapNames[static_cast<int>(o.sensor.tonemap)]), kToneMapNames, chosen))
            edit("render.tonemap", chosen);
        number_field("exposure (EV)", "render.exposure", num(r, "exposure", o.sensor.exposure), -16, 16, 0.02f);
        bool two_sided = o.two_sided;
        if (ImGui::Checkbox("two-sided lighting", &two_sided)) edit("render.two_sided", two_sided ? "true" : "false");
        ImGui::SameLine();
        bool cull = o.cull == CullMode::back;
        if (ImGui::Checkbox("cull back faces", &cull)) edit("render.cull", cull ? "back" : "none");
        ImGui::Text("terms of the equation:");
        Terms t = m_terms;
        ImGui::Checkbox("emission", &t.emission);
        ImGui::SameLine();
        ImGui::Checkbox("ambient", &t.ambient);
        ImGui::SameLine();
        ImGui::Checkbox("diffuse", &t.diffuse);
        ImGui::SameLine();
        ImGui::Checkbox("specular", &t.specular);
        if (!(t == m_terms)) {
            m_terms = t;
            submit();
        }
        // debug views, one click away
        View v = m_view;
        ImGui::Text("view (debug views of the first hit):");
        if (ImGui::BeginTable("views", 4)) {
            ImGui::TableNextColumn();
            if (ImGui::RadioButton("picture", v.aov < 0)) v.aov = -1;
            for (int a = 0; a < static_cast<int>(std::size(kAovNames)); ++a) {
                ImGui::TableNextColumn();
                if (ImGui::RadioButton(std::string(kAovNames[a]).c_str(), v.aov == a)) v.aov = a;
            }
            ImGui::EndTable();
        }
        const bool per_light =
            v.aov >= 0 && (static_cast<Aov>(v.aov) == Aov::ndotl || static_cast<Aov>(v.aov) == Aov::attenuation ||
                           static_cast<Aov>(v.aov) == Aov::spot);
        if (per_light && !m_session.scene().lights.empty())
            ImGui::SliderInt("of light", &v.light, 0, static_cast<int>(m_session.scene().lights.size()) - 1);
        ImGui::Checkbox("pixel probe (hover the picture; read out below it)", &v.probe);
        if (o.renderer == Renderer::path) ImGui::Checkbox("path: keep refining past spp", &v.keep_refining);
        set_view(v);
    }

    void camera_panel() {
        Camera c = m_session.camera();
        bool changed = false;
        float fov = degrees(c.fov);
        if (c.type == Camera::Type::perspective && ImGui::SliderFloat("fov", &fov, 5, 150, "%.1f deg")) {
            c.fov = radians(fov);
            changed = true;
        }
        changed |= ImGui::DragFloat3("position", &c.position.x, 0.05f);
        changed |= ImGui::DragFloat3("look at", &c.look_at.x, 0.05f);
        if (changed && length(c.position - c.look_at) > 1e-6f) move_camera(c);
        if (ImGui::Button("frame (F)")) move_camera(fit(c, m_session.scene().bounds()));
        ImGui::SameLine();
        if (ImGui::Button("reset (R)")) {
            m_session.reset_camera();
            submit();
        }
        ImGui::Checkbox("light handles (drag them in the picture)", &m_handles);
        ImGui::TextDisabled("drag: orbit  shift/right drag: pan  wheel: zoom  WASD QE: fly");
    }

    void environment_panel() {
        const json& doc = m_session.document();
        const Scene& s = m_session.scene();
        color_field("global ambient", "ambient", vec3(doc, "ambient", s.ambient), true);
        const json empty = json::object();
        const json& env = member(doc, "environment") ? doc["environment"] : empty;
        if (!member(env, "file"))
            color_field("environment", "environment.color", vec3(env, "color", s.environment.color), true);
        else
            ImGui::Text("environment: %s", str(env, "file", "").c_str());
        number_field("env. intensity", "environment.intensity", num(env, "intensity", s.environment.intensity), 0, 1e4);
    }

    void lights_panel() {
        const json& doc = m_session.document();
        const Scene& s = m_session.scene();
        const json lights = member(doc, "lights") && doc["lights"].is_array() ? doc["lights"] : json::array();
        static constexpr std::string_view kTypes[] = {"directional", "point", "spot"};
        for (std::size_t i = 0; i < lights.size(); ++i) {
            const json& l = lights[i];
            const std::string p = "lights." + std::to_string(i) + ".";
            const std::string type = str(l, "type", "point");
            ImGui::PushID(static_cast<int>(i));
            const bool open =
                ImGui::TreeNodeEx("light", ImGuiTreeNodeFlags_DefaultOpen, "light %zu: %s", i, type.c_str());
            ImGui::SameLine();
            if (ImGui::SmallButton("remove")) {
                json rest = lights;
                rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
                replace("lights", rest);
                if (open) ImGui::TreePop();
                ImGui::PopID();
                return;
            }
            if (open) {
                const Light* parsed = i < s.lights.size() ? &s.lights[i] : nullptr;
                std::string chosen;
                if (combo("type", type, kTypes, chosen)) {
                    json n = l; // keep the fields the new type takes
                    n["type"] = chosen;
                    if (chosen != "spot") n.erase("cutoff"), n.erase("exponent");
                    if (chosen == "point") n.erase("direction");
                    if (chosen == "directional") n.erase("position"), n.erase("attenuation"), n.erase("radius");
                    replace("lights." + std::to_string(i), n);
                }
                const Vec3 color = vec3(l, "color", {1, 1, 1});
                color_field("color", p + "color", color, true);
                number_field("intensity", p + "intensity", num(l, "intensity", 1), 0, 1e4);
                color_field("ambient", p + "ambient", vec3(l, "ambient", {0, 0, 0}), true);
                color_field("diffuse", p + "diffuse", vec3(l, "diffuse", color), true);
                color_field("specular", p + "specular", vec3(l, "specular", color), true);
                if (parsed) {
                    std::visit(
                        [&](const auto& x) {
                            if constexpr (requires { x.position; })
                                vec_field("position", p + "position", vec3(l, "position", x.position));
                            if constexpr (requires { x.direction; })
                                vec_field("direction", p + "direction", vec3(l, "direction", x.direction), 0.02f);
                            if constexpr (requires { x.attenuation; }) {
                                const Attenuation& a = x.attenuation;
                                vec_field("kc kl kq", p + "attenuation",
                                          vec3(l, "attenuation", {a.constant, a.linear, a.quadratic}), 0.005f);
                            }
                            if constexpr (requires { x.cutoff; }) {
                                number_field("cut-off (deg)", p + "cutoff", num(l, "cutoff", degrees(x.cutoff)), 0, 90,
                                             0.2f);
                                number_field("exponent", p + "exponent", num(l, "exponent", x.exponent), 0, 1000, 0.1f);
                            }
                            if constexpr (requires { x.radius; })
                                number_field("radius", p + "radius", num(l, "radius", x.radius), 0, 1e3, 0.01f);
                        },
                        *parsed);
                }
                ImGui::TreePop();
            }
            ImGui::PopID();
        }
        for (const auto t : kTypes) {
            const std::string label = "add " + std::string(t);
            if (ImGui::Button(label.c_str())) {
                json rest = lights;
                json n = {{"type", std::string(t)}};
                if (t != "directional") n["position"] = {0, 3, 3};
                if (t != "point") n["direction"] = {0, -1, -1};
                rest.push_back(n);
                replace("lights", rest);
            }
            ImGui::SameLine();
        }
        ImGui::NewLine();
        if (s.lights.size() > lights.size())
            ImGui::TextDisabled("%zu more light(s) from model files", s.lights.size() - lights.size());
    }

    void materials_panel() {
        const json& doc = m_session.document();
        const Scene& s = m_session.scene();
        const json* mats = member(doc, "materials");
        static constexpr std::string_view kFresnel[] = {"none", "schlick", "dielectric", "conductor",
                                                        "conductor-approx"};
        static constexpr std::string_view kMetals[] = {"(none)",    "gold",     "silver", "copper",
                                                       "aluminium", "chromium", "brass"};
        if (!mats || !mats->is_object()) {
            ImGui::TextDisabled("no materials block in the scene (model materials are not edited here)");
            return;
        }
        for (const auto& [name, m] : mats->items()) {
            const Material* parsed = nullptr;
            for (const Material& x : s.materials)
                if (x.name == name) parsed = &x;
            if (!parsed || name.find('.') != std::string::npos) continue;
            const std::string p = "materials." + name + ".";
            ImGui::PushID(name.c_str());
            if (ImGui::TreeNodeEx("material", 0, "%s", name.c_str())) {
                std::string chosen;
                if (combo("model", std::string(kReflectionModelNames[static_cast<int>(parsed->model)]),
                          kReflectionModelNames, chosen))
                    edit(p + "model", chosen);
                if (parsed->model == ReflectionModel::pbr) {
                    color_field("base colour", p + "base_color", vec3(m, "base_color", parsed->base_color));
                    number_field("metallic", p + "metallic", num(m, "metallic", parsed->metallic), 0, 1);
                    number_field("roughness", p + "roughness", num(m, "roughness", parsed->roughness), 0, 1);
                    number_field("specular weight", p + "specular_weight",
                                 num(m, "specular_weight", parsed->specular_weight), 0, 100);
                } else {
                    color_field("ambient ka", p + "ambient", vec3(m, "ambient", parsed->ambient));
                    color_field("diffuse kd", p + "diffuse", vec3(m, "diffuse", parsed->diffuse));
                    color_field("specular ks", p + "specular", vec3(m, "specular", parsed->specular));
                    number_field("shininess", p + "shininess", num(m, "shininess", parsed->shininess), 0, 10000, 0.5f,
                                 true);
                    bool normalized = parsed->normalized;
                    if (ImGui::Checkbox("normalised lobe", &normalized))
                        edit(p + "normalized", normalized ? "true" : "false");
                }
                color_field("emission", p + "emission", vec3(m, "emission", parsed->emission), true);
                color_field("reflection", p + "reflection", vec3(m, "reflection", parsed->reflection));
                color_field("transmission", p + "transmission", vec3(m, "transmission", parsed->transmission));
                number_field("ior", p + "ior", num(m, "ior", parsed->ior), 1e-3f, 100, 0.005f);
                if (combo("fresnel", str(m, "fresnel", std::string(kFresnel[static_cast<int>(parsed->fresnel)])),
                          kFresnel, chosen))
                    edit(p + "fresnel", chosen);
                if (combo("metal", str(m, "metal", "(none)"), kMetals, chosen)) {
                    if (chosen == "(none)") {
                        if (m_session.unset(p + "metal")) submit();
                    } else {
                        edit(p + "metal", chosen);
                    }
                }
                ImGui::TreePop();
            }
            ImGui::PopID();
        }
    }

    void panels() {
        const float x = static_cast<float>(picture_width());
        int ww, wh;
        glfwGetWindowSize(m_window, &ww, &wh);
        ImGui::SetNextWindowPos(ImVec2(x, 0));
        ImGui::SetNextWindowSize(ImVec2(static_cast<float>(ww) - x, static_cast<float>(wh)));
        ImGui::Begin("shade view", nullptr,
                     ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                         ImGuiWindowFlags_NoTitleBar);
        ImGui::Text("%s", m_session.path().filename().string().c_str());
        if (!m_session.error().empty()) {
            ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.4f, 1));
            ImGui::TextWrapped("%s", m_session.error().c_str());
            ImGui::PopStyleColor();
        }
        if (!m_message.empty()) ImGui::TextWrapped("%s", m_message.c_str());
        ImGui::InputText("##image", &m_image_path);
        ImGui::SameLine();
        if (ImGui::Button("save picture")) save_image(m_image_path);
        ImGui::InputText("##scene", &m_scene_path);
        ImGui::SameLine();
        if (ImGui::Button("save scene")) save_scene(m_scene_path);
        if (ImGui::CollapsingHeader("Render", ImGuiTreeNodeFlags_DefaultOpen)) render_panel();
        if (ImGui::CollapsingHeader("Camera", ImGuiTreeNodeFlags_DefaultOpen)) camera_panel();
        if (ImGui::CollapsingHeader("Ambient and environment")) environment_panel();
        if (ImGui::CollapsingHeader("Lights", ImGuiTreeNodeFlags_DefaultOpen)) lights_panel();
        if (ImGui::CollapsingHeader("Materials", ImGuiTreeNodeFlags_DefaultOpen)) materials_panel();
        ImGui::End();
    }

    GLFWwindow* m_window;
    Session& m_session;
    Worker m_worker;
    std::vector<Action> m_script;
    bool m_scripted;
    std::size_t m_next = 0;
    int m_wait_frames = 0;
    bool m_wait_converged = false, m_wait_reload = false;
    int m_reloads = 0, m_reloads_before = 0;
    int m_probe_x = -1, m_probe_y = -1; // the probed pixel
    bool m_handles = true;              // light handles drawn on the picture
    int m_drag_light = -1;              // the light whose handle is being dragged
    Clock::time_point m_wait_start;
    std::string m_screenshot;
    bool m_screenshot_window = false;
    bool m_quit = false, m_busy = true, m_has_texture = false;
    int m_exit_code = kExitOk;
    long m_frames_drawn = 0;
    GLuint m_texture = 0;
    Frame m_frame;
    Terms m_terms;
    View m_view;
    std::string m_image_path, m_scene_path, m_message;
};

void on_glfw_error(int, const char*) {} // reported by what failed, in one line

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"shade view: an interactive window on a scene (docs/viewer.md)"};
    app.set_version_flag("--version", std::string("shade ") + SHADE_VERSION);
    std::string scene_path, script_path, screenshot_path, renderer, shading;
    std::vector<std::string> sets;
    int width = 0, height = 0, spp = 0, frames = 0;
    bool allow_outside = false;
    app.add_option("scene", scene_path, "scene (.json) or model file")->required();
    auto* o_renderer = app.add_option("--renderer", renderer, "raster, trace or path")
                           ->check(CLI::IsMember({"raster", "trace", "path"}));
    auto* o_shading = app.add_option("--shading", shading, "flat, gouraud or phong")
                          ->check(CLI::IsMember({"flat", "gouraud", "phong"}));
    auto* o_width = app.add_option("--width", width, "picture width")->check(CLI::Range(1, 16384));
    auto* o_height = app.add_option("--height", height, "picture height")->check(CLI::Range(1, 16384));
    auto* o_spp = app.add_option("--spp", spp, "samples per pixel")->check(CLI::Range(1, 1048576));
    app.add_option("--set", sets, "change a scene field: PATH=VALUE (as shade render --set)");
    app.add_option("--script", script_path, "run a scripted session (docs/viewer.md#scripts)")
        ->check(CLI::ExistingFile);
    auto* o_shot = app.add_option("--screenshot", screenshot_path, "write the converged picture to this PNG and quit");
    app.add_option("--frames", frames, "with --screenshot: window frames to wait after convergence")
        ->check(CLI::Range(0, 100000));
    app.add_flag("--allow-outside-paths", allow_outside, "let model files refer to files outside their folder");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        std::string msg = e.what();
        if (e.get_exit_code() == 0) return app.exit(e);
        std::cerr << "shade: error: " << msg << "\n";
        return kExitUsage;
    }

    std::vector<SceneOverride> overrides;
    if (*o_renderer) overrides.push_back({"render.renderer", renderer});
    if (*o_shading) overrides.push_back({"render.shading", shading});
    if (*o_width) overrides.push_back({"image.width", std::to_string(width)});
    if (*o_height) overrides.push_back({"image.height", std::to_string(height)});
    if (*o_spp) overrides.push_back({"render.spp", std::to_string(spp)});
    for (const std::string& s : sets) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0) {
            std::cerr << "shade: error: --set: expected PATH=VALUE, found '" << s << "'\n";
            return kExitUsage;
        }
        overrides.push_back({s.substr(0, eq), s.substr(eq + 1)});
    }

    try {
        std::vector<Action> script;
        if (!script_path.empty()) script = read_script(script_path);
        if (*o_shot) {
            script.push_back({"wait-converged", {}, 0});
            script.push_back({"wait-frames", {std::to_string(frames)}, 0});
            script.push_back({"screenshot", {screenshot_path}, 0});
            script.push_back({"quit", {}, 0});
        }
        Session session(scene_path, overrides, allow_outside);

        glfwSetErrorCallback(on_glfw_error);
        if (!glfwInit()) {
            std::cerr << "shade: error: no display: shade view needs a window (is DISPLAY set? without a screen, run "
                         "it under xvfb-run)\n";
            return kExitFailure;
        }
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_FALSE);
        const int w = session.options().width + kPanelWidth;
        const int h = std::max(session.options().height + kStatusHeight, 720);
        const std::string title = "shade view - " + session.path().filename().string();
        GLFWwindow* window = glfwCreateWindow(w, h, title.c_str(), nullptr, nullptr);
        if (!window) {
            glfwTerminate();
            std::cerr << "shade: error: cannot open an OpenGL 3.3 window on this display\n";
            return kExitFailure;
        }
        glfwMakeContextCurrent(window);
        glfwSwapInterval(script.empty() ? 1 : 0);
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr; // no imgui.ini in the working folder
        ImGui::StyleColorsDark();
        ImGui_ImplGlfw_InitForOpenGL(window, true);
        ImGui_ImplOpenGL3_Init("#version 330");
        int code;
        {
            Viewer viewer(window, session, std::move(script));
            code = viewer.run();
        }
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
        glfwDestroyWindow(window);
        glfwTerminate();
        return code;
    } catch (const InputError& e) {
        for (const Diagnostic& d : e.diagnostics()) std::cerr << "shade: error: " << d.to_string() << "\n";
        return kExitFailure;
    } catch (const std::exception& e) {
        std::cerr << "shade: error: " << e.what() << "\n";
        return kExitFailure;
    }
}
