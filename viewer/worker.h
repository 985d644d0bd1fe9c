// The viewer's render thread. The UI submits jobs (a scene, its options, what to show); the
// worker renders the newest one with shade's renderers, cancelling the one in flight (the
// renderers' progress hook throws when a newer job is waiting; the path tracer's pass takes the
// cancel flag), develops the film with shade's sensor and publishes frames that the UI takes
// without waiting. The rasterizer's frame is final at once; the Whitted tracer first shows a
// quarter-resolution preview; the path tracer refines pass by pass up to options.spp (or on).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "shade/image.h"
#include "shade/options.h"
#include "shade/raster.h"
#include "shade/scene.h"
#include "shade/trace.h"

namespace shade::view {

/// Which terms of the lighting equation the picture keeps (the viewer's switches). A term
/// switched off is zeroed in the worker's copy of the scene: emission in every material; ambient
/// in the global ambient and every light's ambient; diffuse and specular in every material's
/// kd / ks (classic models; a pbr material keeps its lobes).
struct Terms {
    bool emission = true, ambient = true, diffuse = true, specular = true;
    bool operator==(const Terms&) const = default;
};

/// What the window shows: the picture, or one debug view (render_aovs).
struct View {
    int aov = -1;       ///< -1: the picture; else an index into kAovNames
    int light = 0;      ///< for the per-light views
    bool probe = false; ///< also render every view for the pixel probe
    /// The path tracer goes on past options.spp, up to max_spp(path), while nothing changes.
    bool keep_refining = false;
    bool operator==(const View&) const = default;
};

struct Job {
    std::shared_ptr<const Scene> scene;
    RenderOptions options;
    Terms terms;
    View view;
    /// Only the sensor settings changed since the last job: develop its film again when it was
    /// finished (otherwise render).
    bool sensor_only = false;
};

/// A picture ready to show.
struct Frame {
    std::uint64_t generation = 0; ///< of the job it belongs to
    bool final = false;           ///< nothing more will come for this job
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb; ///< sRGB bytes through the sensor, row 0 at the top
    Film film;                     ///< the linear film it was developed from (none for a value view)
    DisplayImage values;           ///< a value debug view's display values (aov_display_image), else none
    SensorSettings sensor;         ///< how
    int samples = 0, target = 0;   ///< path tracer: samples so far and the goal
    double ms = 0;                 ///< render time of this frame
    std::string what;              ///< "raster", "trace preview", ...
    std::vector<AovImage> probe;   ///< every debug view at full resolution when the probe is on
};

/// The scene with the switched-off terms zeroed (see Terms).
Scene apply_terms(Scene s, const Terms& t);

class Worker {
  public:
    Worker();
    ~Worker();
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;

    /// Queues `job`, cancelling the one in flight; returns its generation.
    std::uint64_t submit(Job job);
    /// The newest published frame not taken yet.
    std::optional<Frame> take();
    /// Generation of the newest job submitted.
    std::uint64_t generation() const { return m_submitted.load(); }

  private:
    void run();
    void publish(Frame f);

    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::optional<Job> m_pending;
    std::uint64_t m_pending_generation = 0;
    std::optional<Frame> m_frame;
    std::atomic<std::uint64_t> m_submitted{0};
    std::atomic<bool> m_cancel{false};
    bool m_quit = false;
    // For sensor-only jobs: the generation of the last job started and its final frame, if it
    // finished. Worker thread only.
    std::uint64_t m_started = 0;
    std::optional<Frame> m_last_final;
    Rasterizer m_raster;  // the render thread's: its buffers are kept from frame to frame
    std::thread m_thread; // last: it starts once every member above is constructed
};

} // namespace shade::view
