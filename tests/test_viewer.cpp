// The viewer's core without a window: edits go through the scene reader (and are taken back when
// it rejects them), saved scenes read back to what was shown, and the render worker cancels the
// render in flight and publishes what shade's renderers and sensor make.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "camera.h"
#include "session.h"
#include "shade/raster.h"
#include "worker.h"

using namespace shade;
using namespace shade::view;

namespace {
const std::string kScene = std::string(SHADE_TEST_DATA) + "/../viewer/scene.json";

const Material& material(const Scene& s, const std::string& name) {
    for (const Material& m : s.materials)
        if (m.name == name) return m;
    throw std::runtime_error("no material " + name);
}

// Takes frames until the final one of generation `g` (at most 60 s); every frame taken is kept.
Frame wait_final(Worker& w, std::uint64_t g, std::vector<Frame>* seen = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
        if (auto f = w.take()) {
            if (seen) seen->push_back(*f);
            if (f->generation == g && f->final) return *f;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ADD_FAILURE() << "no final frame for generation " << g;
    return {};
}
} // namespace

TEST(ViewerSession, EditsGoThroughTheReader) {
    Session s(kScene, {}, false);
    EXPECT_EQ(material(s.scene(), "red").shininess, 64);
    const auto v0 = s.version();
    ASSERT_TRUE(s.set("materials.red.shininess", "6"));
    EXPECT_EQ(material(s.scene(), "red").shininess, 6);
    EXPECT_GT(s.version(), v0);
    EXPECT_TRUE(s.error().empty());
    // the reader's range check, in one place: rejected, the last scene kept, the edit taken back
    const auto v1 = s.version();
    EXPECT_FALSE(s.set("materials.red.shininess", "-5"));
    EXPECT_NE(s.error().find("materials.red.shininess: -5 is out of range"), std::string::npos) << s.error();
    EXPECT_EQ(material(s.scene(), "red").shininess, 6);
    EXPECT_EQ(s.version(), v1);
    ASSERT_EQ(s.overrides().size(), 1u);
    EXPECT_EQ(s.overrides()[0].value, "6");
    EXPECT_FALSE(s.set("materials.red.shinyness", "3")); // unknown field, with the reader's hint
    EXPECT_NE(s.error().find("did you mean 'shininess'"), std::string::npos) << s.error();
    // a whole array replaced: a light added, then removed again
    nlohmann::json lights = s.document()["lights"];
    lights.push_back({{"type", "directional"}, {"direction", {0, -1, 0}}});
    ASSERT_TRUE(s.replace("lights", lights.dump()));
    EXPECT_EQ(s.scene().lights.size(), 3u);
    ASSERT_TRUE(s.unset("lights"));
    EXPECT_EQ(s.scene().lights.size(), 2u);
}

TEST(ViewerSession, SettlesTheOptionsAsShadeRenderDoes) {
    // The rule shade render applies once the file and the flags are read (settle_options): each
    // renderer's default depth, spp 1, as many samples as the path tracer takes under a time limit,
    // and the renderer's spp limit, as the reader's error.
    Session s(kScene, {}, false);
    EXPECT_EQ(s.options().spp, 1);
    EXPECT_EQ(s.options().max_depth, 5);
    ASSERT_TRUE(s.set("render.renderer", "\"path\""));
    EXPECT_EQ(s.options().spp, 1);
    EXPECT_EQ(s.options().max_depth, 16);
    ASSERT_TRUE(s.set("render.time", "2"));
    EXPECT_EQ(s.options().spp, 1 << 20);
    ASSERT_TRUE(s.set("render.spp", "300"));
    EXPECT_EQ(s.options().spp, 300); // a given count wins over the time limit's
    EXPECT_FALSE(s.set("render.renderer", "\"raster\""));
    EXPECT_NE(s.error().find("render.spp: 300 samples per pixel is more than the raster renderer takes: at most 256"),
              std::string::npos)
        << s.error();
    EXPECT_EQ(s.options().renderer, Renderer::path); // the edit taken back
}

TEST(ViewerSession, SavedSceneHasTheEditsAndTheCamera) {
    Session s(kScene, {{"render.shading", "flat"}}, false);
    ASSERT_TRUE(s.set("lights.0.cutoff", "12.5"));
    Camera c = s.camera();
    c.position = {4, 1.5f, -3.25f};
    c.fov = radians(55);
    s.set_camera(c);
    const std::string saved = s.saved_json("saved.json");
    RenderOptions o;
    const Scene back = parse_scene(saved, "saved.json", std::filesystem::path(kScene).parent_path(), o);
    EXPECT_EQ(back.camera.position.x, 4);
    EXPECT_EQ(back.camera.position.z, -3.25f);
    EXPECT_NEAR(back.camera.fov, radians(55), 1e-6f);
    EXPECT_NEAR(std::get<SpotLight>(back.lights[0]).cutoff, radians(12.5f), 1e-6f);
    EXPECT_EQ(o.shading, ShadingFrequency::flat);
    // and an edit after a camera move keeps the moved camera
    ASSERT_TRUE(s.set("materials.red.shininess", "3"));
    EXPECT_EQ(s.camera().position.x, 4);
}

TEST(ViewerWorker, TermsSwitchedOffAreZeroed) {
    Session s(kScene, {}, false);
    const Scene t = apply_terms(s.scene(), {true, false, true, false});
    EXPECT_EQ(max_component(t.ambient), 0);
    for (const Material& m : t.materials) EXPECT_EQ(max_component(m.specular) + max_component(m.ambient), 0);
    EXPECT_EQ(material(t, "red").diffuse.x, material(s.scene(), "red").diffuse.x);
}

TEST(ViewerWorker, CancelsTheRenderInFlightAndShowsShadesPicture) {
    Session s(kScene, {}, false);
    Worker w;
    Job slow{s.shared_scene(), s.options()}; // the Whitted tracer, large: seconds
    slow.options.renderer = Renderer::trace;
    slow.options.width = 1280, slow.options.height = 960, slow.options.spp = 64;
    const auto g1 = w.submit(slow);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    Job quick{s.shared_scene(), s.options()};
    const auto t0 = std::chrono::steady_clock::now();
    const auto g2 = w.submit(quick);
    const double submit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(submit_ms, 50); // the UI never waits for the render in flight
    std::vector<Frame> seen;
    const Frame f = wait_final(w, g2, &seen);
    for (const Frame& x : seen) EXPECT_FALSE(x.generation == g1 && x.final) << "the cancelled render finished";
    // the picture is shade's: the rasterizer's film, through the sensor as shade render writes it
    Film film = render_raster(s.scene(), s.options());
    film.alpha.clear();
    EXPECT_EQ(f.rgb, quantize8(develop(film, s.options().sensor), s.options().sensor.dither));
    // a new exposure develops the same film again without rendering
    Job brighter = quick;
    brighter.options.sensor.exposure = 1;
    brighter.sensor_only = true;
    const Frame b = wait_final(w, w.submit(brighter));
    EXPECT_NE(b.what.find("developed again"), std::string::npos) << b.what;
    EXPECT_EQ(b.rgb, quantize8(develop(film, brighter.options.sensor), brighter.options.sensor.dither));
}

// The camera moves and light handles, against the library's own projection (camera_matrices).
TEST(ViewerCamera, MovesAndHandlesFollowThePicture) {
    Session s(kScene, {}, false);
    const Camera c = s.camera();
    const Bounds3 b = s.scene().bounds();
    const int w = 160, h = 120;
    // a light's handle dragged by (dx, dy) pixels moves its picture by exactly that
    const Vec3 p = std::get<SpotLight>(s.scene().lights[0]).position;
    const Vec2 before = *project(c, p, w, h, b);
    const Vec2 after = *project(c, drag_point(c, p, 12, -7, h), w, h, b);
    EXPECT_NEAR(after.x - before.x, 12, 1e-3f);
    EXPECT_NEAR(after.y - before.y, -7, 1e-3f);
    // look_at is the picture's centre; panning drags the scene at its depth along with the mouse
    const Vec2 centre = *project(c, c.look_at, w, h, b);
    EXPECT_NEAR(centre.x, w / 2.0f, 1e-3f);
    EXPECT_NEAR(centre.y, h / 2.0f, 1e-3f);
    const Vec2 panned = *project(pan(c, 10, 5, h), c.look_at, w, h, b);
    EXPECT_NEAR(panned.x - centre.x, 10, 1e-3f);
    EXPECT_NEAR(panned.y - centre.y, 5, 1e-3f);
    // orbiting keeps the distance to look_at and look_at in the centre; zoom shortens it by 0.85^steps
    const Camera o = orbit(c, radians(40), radians(15));
    EXPECT_NEAR(length(o.position - o.look_at), length(c.position - c.look_at), 1e-4f);
    EXPECT_GT(length(o.position - c.position), 1);
    EXPECT_NEAR(length(zoom(c, 2).position - c.look_at), 0.85f * 0.85f * length(c.position - c.look_at), 1e-4f);
    // framing puts the whole scene in view
    const Camera f = fit(c, b);
    for (int i = 0; i < 8; ++i) {
        const Vec3 corner{i & 1 ? b.hi.x : b.lo.x, i & 2 ? b.hi.y : b.lo.y, i & 4 ? b.hi.z : b.lo.z};
        const Vec2 q = *project(f, corner, w, w, b); // a square picture: the vertical fov bounds both axes
        EXPECT_GE(q.x, 0);
        EXPECT_LE(q.x, w);
        EXPECT_GE(q.y, 0);
        EXPECT_LE(q.y, w);
    }
}
