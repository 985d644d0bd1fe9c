// What the subcommands of the `shade` command line share: exit codes, the flags bound to
// RenderOptions (RenderFlags, OutputFlags), error reporting (one line per diagnostic, agreed on by
// every rank of an MPI job), the progress bar and the SIGINT flag. The subcommands themselves live
// in one file each (app/cmd_*.cpp) behind the dispatcher of app/main.cpp.
#pragma once

#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <exception>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "shade/io.h"

namespace shade::app {

/// The shortest text that reads back as `v` (no %g rounding that would hide the value).
template <class T> std::string exact(T v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

/// Exit codes (docs/cli.md).
constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2, kExitDifferent = 3;

/// The names of a name table, as CLI11's IsMember wants them.
template <std::size_t N> std::vector<std::string> names(const std::string_view (&n)[N]) {
    return {std::begin(n), std::end(n)};
}
/// The enumerator named `s` in the table `n` (a name CLI11 has already checked).
template <class E, std::size_t N> E enum_of(const std::string& s, const std::string_view (&n)[N]) {
    return static_cast<E>(shade::find_name(s, n));
}

/// A number in [lo, hi] (`integer`: a whole number). Its messages quote the value exactly as
/// given: "'abc' is not a number", "'1e400' is out of range", "'nan' is not a finite number",
/// "'300' is out of range: expected 1..256". NaN and infinities are always refused.
CLI::Validator number(double lo, double hi, bool integer = false);

/// One of `choices` (a name table's names, say): "'smooth' is not one of flat, gouraud, phong
/// (did you mean ...?)".
CLI::Validator one_of(std::vector<std::string> choices);

/// A number that is finite and >= 0.
extern const CLI::Validator kFiniteNonNegative;

/// One line on stderr: `shade: LEVEL: TEXT`, TEXT made printable (shade::printable), so no
/// control byte from a file or an argument reaches the terminal. Every message of the CLI goes
/// through it.
void say(const char* level, const std::string& text);

/// The one-line message for a failed parse of the command line: an unknown subcommand or flag
/// with the closest one ("did you mean"), a missing argument, a value CLI11 refused; prefixed
/// with the subcommand's name.
std::string usage_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv);

/// Seconds of wall-clock time (steady clock) since `t0`: every timing the CLI prints.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The `--aov` view that is the path tracer's own: the variance of its mean per pixel.
constexpr std::string_view kVarianceAov = "variance";

template <class... F> struct Overload : F... { using F::operator()...; };
template <class... F> Overload(F...) -> Overload<F...>;

/// One line on stderr per diagnostic: `shade: LEVEL: FILE:LINE:COL: message` (through say()).
void print_diagnostics(const std::vector<shade::Diagnostic>& ds, const char* level);

/// The exit code and message of a failure, as main() reports it (`message` ends with a newline).
int describe_error(std::exception_ptr e, std::string& message);

/// A failure every rank of a job agreed on (docs/distributed.md): rank 0 prints the message of
/// the first rank that failed, every rank exits with the code.
struct JobFailure {
    int code;
    std::string message;
};

/// Collective under MPI: every rank reports whether it failed; when any did, every rank throws
/// the same JobFailure. A plain run throws its own failure as is.
void agree(std::exception_ptr failure);

/// Runs `f` on every rank, then agree()s on whether it failed anywhere.
template <class F> void on_every_rank(F&& f) {
    std::exception_ptr failure;
    try {
        f();
    } catch (const JobFailure&) {
        throw; // already agreed by every rank inside `f`
    } catch (...) {
        failure = std::current_exception();
    }
    agree(failure);
}

/// A progress bar with ETA on stderr, drawn only when stderr is a terminal, at most 20 times a
/// second. Called from one thread at a time.
class Progress {
  public:
    explicit Progress(bool enabled) : m_enabled(enabled), m_start(std::chrono::steady_clock::now()) {}
    bool enabled() const { return m_enabled; }
    /// `f`: the fraction done, 0..1; `detail` follows the bar (e.g. samples and rays/s).
    void operator()(float f, const std::string& detail = {});
    void finish();

  private:
    bool m_enabled;
    std::chrono::steady_clock::time_point m_start, m_drawn{};
    int m_columns = 0;
};

/// SIGINT during a path-traced render (docs/cli.md#interrupting-a-path-traced-render): the first
/// sets the flag (the render stops after the passes done so far and the picture is written) and
/// gives SIGINT to on_fatal_signal, so a second one ends the process at once (leaving no
/// temporary file).
extern std::atomic<bool> g_interrupted;
extern "C" void on_sigint(int);

/// The flags every rendering command shares, bound to RenderOptions field by field: a flag given
/// on the command line overrides the scene file's setting.
struct RenderFlags {
    int width = 0, height = 0, spp = 1, threads = 0, max_depth = 5, light_samples = 16;
    float exposure = 0, white = 0, aperture = 0, focus_distance = 0, fov = 0;
    std::string env;
    double time_limit = 0;
    std::uint32_t seed = 0;
    std::string shading, tonemap, lighting, math, cull, two_sided, renderer, dither, model, path_sampling;
    std::string up = "y", camera = "file"; // a model file given directly: its up axis, its camera
    std::vector<std::string> sets;
    bool allow_outside_paths = false, no_russian_roulette = false, ground = false;
    CLI::Option *o_width, *o_height, *o_shading, *o_spp, *o_threads, *o_exposure, *o_tonemap, *o_white, *o_lighting,
        *o_math, *o_cull, *o_two_sided, *o_renderer, *o_depth, *o_light_samples, *o_seed, *o_dither, *o_model, *o_time,
        *o_path_sampling, *o_no_rr, *o_aperture, *o_focus, *o_fov, *o_env, *o_up, *o_camera;

    void bind(CLI::App* app);

    std::vector<shade::SceneOverride> overrides() const { return parse_assignments(sets, "--set"); }

    /// PATH=VALUE strings as overrides; a string without '=' is a CLI::ValidationError of `flag`.
    static std::vector<shade::SceneOverride> parse_assignments(const std::vector<std::string>& list, const char* flag);

    void apply(shade::RenderOptions& o) const;

    /// --model: every material converted to one reflection model; --aperture, --focus-distance,
    /// --fov; --env. For scene files and model files alike.
    void apply(shade::Scene& s) const;

    /// Loads a scene to render and settles its options: the file's settings, then the flags, then
    /// what depends on the renderer the two chose together (the depth's default, the spp limit).
    shade::Scene load(const std::string& path, shade::RenderOptions& o, shade::Warnings* warnings,
                      const std::vector<shade::SceneOverride>& extra = {}) const;
};

/// Output flags of `render`.
struct OutputFlags {
    int bits = 8, jpeg_quality = 95;
    bool exr_half = false, alpha = false;
    CLI::Option *o_bits = nullptr, *o_exr_half = nullptr, *o_alpha = nullptr, *o_jpeg_quality = nullptr;
    void bind(CLI::App* app);
    shade::OutputOptions options() const { return {bits, exr_half, alpha, jpeg_quality}; }
    /// A warning for each flag given that the format of `out` ignores (--alpha with JPEG, HDR or
    /// PFM; --bit-depth 16 with anything but PNG; --exr-half without EXR; --jpeg-quality without JPEG).
    std::vector<std::string> ignored(const std::string& out) const;
};

/// A usage error not found by CLI11 (exit 2), e.g. an output format that is not known.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Checks an output path before any work is done: its extension is one of `extensions` (else a
/// UsageError listing them), shade::check_output_path holds (the folder exists and is writable,
/// the path is not a folder, device or FIFO) and it is not the same file as any of `inputs`
/// (IoError).
void check_output(const std::string& out, std::span<const std::string_view> extensions,
                  const std::vector<std::string>& inputs);

/// Refuses, before anything is allocated, a frame whose buffers would not fit in this machine's
/// memory, or a raster or trace frame of more than 2^32 samples (16384x16384 at 16 spp); the
/// message gives the size it would need. Throws IoError.
void check_request_size(const shade::RenderOptions& o);

/// SIGTERM, SIGHUP, SIGINT and SIGXFSZ (a file-size limit hit while writing) remove the temporary files of writes in
/// progress (shade::remove_partial_outputs) and then end the process as the signal would.
void remove_partial_outputs_on_signals();
extern "C" void on_fatal_signal(int);

/// A subcommand: its flags bound to its own fields, then run after a successful parse.
class Command {
  public:
    virtual ~Command() = default;
    /// Adds the subcommand and its flags to `parent`; returns the subcommand.
    virtual CLI::App* bind(CLI::App& parent) = 0;
    /// Runs the parsed subcommand; returns the exit code. Throws what main() reports.
    virtual int run() = 0;
    /// Whether it splits its work over the ranks of an MPI job (docs/distributed.md).
    virtual bool distributed() const { return false; }
};

std::unique_ptr<Command> make_render_command();
std::unique_ptr<Command> make_info_command();
std::unique_ptr<Command> make_compare_command();
std::unique_ptr<Command> make_grid_command();
std::unique_ptr<Command> make_plot_command();
std::unique_ptr<Command> make_bench_command();

} // namespace shade::app
