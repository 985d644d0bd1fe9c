// The viewer's render thread (see worker.h).
#include "worker.h"

#include <chrono>

#include "shade/path.h"
#include "shade/raster.h"

namespace shade::view {

namespace {
struct Cancelled {};

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Through the sensor as `shade render` writes a PNG without --alpha: coverage dropped (the film
// is premultiplied over black), then developed and quantised to 8 bits.
void develop_into(Frame& f, const SensorSettings& sensor) {
    f.rgb = develop8(f.film, sensor, false);
    f.width = f.film.width;
    f.height = f.film.height;
    f.sensor = sensor;
}
} // namespace

Scene apply_terms(Scene s, const Terms& t) {
    if (!t.ambient) {
        s.ambient = {0, 0, 0};
        for (Light& l : s.lights) std::visit([](auto& x) { x.color.ambient = {0, 0, 0}; }, l);
    }
    for (Material& m : s.materials) {
        if (!t.emission) m.emission = {0, 0, 0};
        if (!t.diffuse) m.diffuse = {0, 0, 0};
        if (!t.specular) m.specular = {0, 0, 0};
        if (!t.ambient) m.ambient = {0, 0, 0};
    }
    return s;
}

Worker::Worker() : m_thread([this] { run(); }) {}

Worker::~Worker() {
    {
        std::lock_guard lock(m_mutex);
        m_quit = true;
        m_cancel = true;
    }
    m_wake.notify_all();
    m_thread.join();
}

std::uint64_t Worker::submit(Job job) {
    std::uint64_t g;
    {
        std::lock_guard lock(m_mutex);
        g = ++m_pending_generation;
        m_pending = std::move(job);
        m_cancel = true;
        m_submitted = g;
    }
    m_wake.notify_all();
    return g;
}

std::optional<Frame> Worker::take() {
    std::lock_guard lock(m_mutex);
    std::optional<Frame> f = std::move(m_frame);
    m_frame.reset();
    return f;
}

void Worker::publish(Frame f) {
    {
        std::lock_guard lock(m_mutex);
        m_frame = std::move(f);
    }
}

void Worker::run() {
    for (;;) {
        Job job;
        std::uint64_t gen = 0;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait(lock, [&] { return m_quit || m_pending; });
            if (m_quit) return;
            job = std::move(*m_pending);
            m_pending.reset();
            gen = m_pending_generation;
            m_cancel = false;
        }
        // A new sensor on a finished film: develop it again, render nothing.
        if (job.sensor_only && m_last_final && m_last_final->generation == m_started && job.view.aov < 0) {
            Frame f = *m_last_final;
            f.generation = gen;
            const auto t0 = Clock::now();
            develop_into(f, job.options.sensor);
            f.ms = ms_since(t0);
            f.what += " (developed again)";
            m_started = gen;
            m_last_final = f;
            publish(std::move(f));
            continue;
        }
        m_started = gen;
        m_last_final.reset();
        const auto check = [&](float) {
            if (m_cancel.load()) throw Cancelled{};
        };
        try {
            const Scene scene = apply_terms(*job.scene, job.terms);
            const RenderOptions& o = job.options;
            Frame f;
            f.generation = gen;
            auto t0 = Clock::now();
            if (job.view.aov >= 0) { // a debug view
                const Aov a = static_cast<Aov>(job.view.aov);
                std::vector<AovImage> images = render_aovs(scene, o, std::span(&a, 1));
                check(0);
                const std::size_t i = std::min<std::size_t>(job.view.light, images.empty() ? 0 : images.size() - 1);
                f.final = true;
                f.ms = ms_since(t0);
                if (!images.empty() && images[i].radiance()) { // a term: through the sensor like the picture
                    f.film = std::get<Film>(images[i].image);
                    f.what = images[i].name;
                    develop_into(f, o.sensor);
                } else {
                    // plain values, shown as they are (as shade render --aov writes them)
                    if (images.empty()) { // a per-light view of a scene without lights: black
                        f.values.width = o.width;
                        f.values.height = o.height;
                        f.values.values.assign(static_cast<std::size_t>(o.width) * o.height * 3, 0.0f);
                        f.what = std::string(kAovNames[job.view.aov]) + " (no lights)";
                    } else {
                        f.values = aov_display_image(images[i].name, std::get<ValueImage>(images[i].image));
                        f.what = images[i].name;
                    }
                    f.rgb = quantize8(f.values, false);
                    f.width = f.values.width;
                    f.height = f.values.height;
                    f.sensor = {0, ToneMap::clamp, INFINITY, false};
                }
            } else if (o.renderer == Renderer::raster) {
                f.film = m_raster.render(scene, o, check);
                f.ms = ms_since(t0);
                f.final = true;
                f.what = "raster";
                develop_into(f, o.sensor);
            } else if (o.renderer == Renderer::trace) {
                RenderOptions preview = o; // a quarter of the resolution, one sample
                preview.width = std::max(1, o.width / 4);
                preview.height = std::max(1, o.height / 4);
                preview.spp = 1;
                if (o.width * o.height >= 64 * 64) {
                    Frame p;
                    p.generation = gen;
                    p.film = render_trace(scene, preview, check);
                    p.ms = ms_since(t0);
                    p.what = "trace preview";
                    develop_into(p, o.sensor);
                    publish(std::move(p));
                    t0 = Clock::now();
                }
                f.film = render_trace(scene, o, check);
                f.ms = ms_since(t0);
                f.final = true;
                f.what = "trace";
                develop_into(f, o.sensor);
            } else { // the path tracer, pass by pass: 1, 2, 4, ... samples a pass, up to the goal
                PathTracer tracer(scene, o);
                const int goal = job.view.keep_refining ? max_spp(Renderer::path) : o.spp;
                int pass = 1;
                while (tracer.samples() < goal) {
                    const auto p0 = Clock::now();
                    const int count = std::min(pass, goal - tracer.samples());
                    if (!tracer.render_pass(count, {}, &m_cancel)) throw Cancelled{};
                    Frame p;
                    p.generation = gen;
                    p.film = tracer.film();
                    p.samples = tracer.samples();
                    p.target = goal;
                    p.ms = ms_since(p0);
                    p.what = "path";
                    p.final = tracer.samples() >= goal;
                    develop_into(p, o.sensor);
                    if (p.final) {
                        f = std::move(p);
                        break;
                    }
                    publish(std::move(p));
                    pass = std::min(pass * 2, 64);
                }
            }
            if (job.view.probe) {
                std::vector<Aov> all;
                for (int a = 0; a < static_cast<int>(std::size(kAovNames)); ++a) all.push_back(static_cast<Aov>(a));
                f.probe = render_aovs(scene, o, all);
                check(0);
            }
            m_last_final = f;
            publish(std::move(f));
        } catch (const Cancelled&) {
            // a newer job is waiting
        } catch (const std::exception& e) {
            Frame f;
            f.generation = gen;
            f.final = true;
            f.what = std::string("render failed: ") + e.what();
            publish(std::move(f));
        }
    }
}

} // namespace shade::view
