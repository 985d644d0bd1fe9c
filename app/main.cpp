// The `shade` command line: flags -> RenderOptions -> library calls -> exit code. It binds
// flags and reports; it holds no rendering logic. Exit codes (docs/cli.md): 0 success,
// 1 bad input or failure, 2 bad usage, 3 `shade compare` found the images differ beyond the
// threshold; a second Ctrl-C during a path-traced render ends it by SIGINT (130 in a shell).
// This file only dispatches: each subcommand lives in its own app/cmd_*.cpp, the shared flags,
// errors and progress in app/cli.h.
#include <iostream>
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli.h"
#include "distributed.h"
#include "shade/version.h"

using namespace shade::app;

int main(int argc, char** argv) {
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
