// The `shade` command line: flags -> RenderOptions -> library calls -> exit code. It binds
// flags and reports; it holds no rendering logic. Exit codes (docs/cli.md): 0 success,
// 1 bad input or failure, 2 bad usage, 3 `shade compare` found the images differ beyond the
// threshold; a second Ctrl-C during a path-traced render ends it by SIGINT (130 in a shell).
// This file only dispatches: each subcommand lives in its own app/cmd_*.cpp, the shared flags,
// errors and progress in app/cli.h.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include "cli.h"
#include "distributed.h"
#include "shade/version.h"

using namespace shade::app;

namespace {

// `shade view ARGS...` runs the viewer, the shade-view binary beside this one (docs/viewer.md),
// with the same arguments, as git runs its subcommands. Returns only when it cannot.
int exec_viewer(int argc, char** argv) {
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::filesystem::path viewer = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "shade-view";
    if (!std::filesystem::exists(viewer)) {
        say("error", "the viewer is not built: install libglfw3-dev and libimgui-dev (scripts/install-deps.sh) and "
                     "rebuild");
        return kExitFailure;
    }
    std::vector<char*> args{const_cast<char*>(viewer.c_str())};
    for (int i = 2; i <= argc; ++i) args.push_back(argv[i]); // argv[argc] is the closing null
    ::execv(viewer.c_str(), args.data());
    say("error", viewer.string() + ": " + std::strerror(errno));
    return kExitFailure;
}

} // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && std::strcmp(argv[1], "view") == 0) return exec_viewer(argc, argv);
    CLI::App app{"shade: the shading algorithms of computer graphics, faithfully, measurably and fast"};
    app.set_version_flag("--version", std::string("shade ") + SHADE_VERSION);
    app.require_subcommand(1);

    struct Entry {
        std::unique_ptr<Command> command;
        CLI::App* sub;
    };
    std::vector<Entry> commands;
    for (auto make : {make_render_command, make_info_command, make_compare_command, make_grid_command,
                      make_plot_command, make_bench_command}) {
        std::unique_ptr<Command> c = make();
        CLI::App* sub = c->bind(app);
        commands.push_back({std::move(c), sub});
    }

    app.add_subcommand("view", "open an interactive window on a scene (docs/viewer.md; `shade view --help`)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {
        return app.exit(e) == 0 ? kExitOk : kExitUsage;
    } catch (const CLI::ParseError& e) {
        say("error", usage_error(app, e, argc, argv));
        return kExitUsage;
    }
    Command* chosen = nullptr;
    for (const Entry& e : commands)
        if (*e.sub) chosen = e.command.get();

    // Under mpirun or srun with more than one rank, `render` and `grid` split their work over
    // the ranks (docs/distributed.md); rank 0 prints and writes, the others print only errors.
    struct LeaveJob {
        ~LeaveJob() { cluster_finalize(); }
    } leave_job;
    if (chosen->distributed()) cluster_init(argc, argv);
    const int rank = cluster_rank();
    remove_partial_outputs_on_signals(); // a killed write leaves no temporary file

    try {
        return chosen->run();
    } catch (const JobFailure& e) { // every rank failed together: rank 0 speaks for the job
        if (rank == 0) std::cerr << e.message;
        return e.code;
    } catch (...) {
        std::string message;
        const int code = describe_error(std::current_exception(), message);
        std::cerr << message;
        return code;
    }
}
