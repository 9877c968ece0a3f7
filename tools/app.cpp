// The `boxwood` app: the top-level parser over every registered subcommand, the registry, and
// the mapping of errors to exit statuses (DESIGN.md s.5): 0 success, 2 bad usage, 1 any other
// failure; every failure is one line on stderr.
#include "app.h"

#include <algorithm>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "boxwood/core/error.h"
#include "commands.h"

namespace {

using namespace boxwood;
using namespace boxwood::cli;

constexpr int exit_failure = 1;
constexpr int exit_usage = 2;

/// Writes one error line and returns `status`.
int fail(const std::string& where, const std::string& message, int status, bool hint = false) {
    std::cerr << where << ": " << one_line(message);
    if (hint) std::cerr << " (run '" << where << " --help')";
    std::cerr << '\n';
    return status;
}

int run(int argc, char** argv, bool parse_only) {
    CLI::App app{
        "boxwood: a CPU ray tracer. Imports OBJ/PLY/glTF scenes, builds acceleration structures "
        "(brute force, BVH 2/4/8-wide, kD-tree, BIH, grid, octree), answers ray queries, renders "
        "images, measures its samplers' convergence and benchmarks itself against Embree.",
        "boxwood"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "boxwood 0.1.0");
    app.footer("Run 'boxwood SUBCOMMAND --help' for the options of a subcommand.\n"
               "Exit status: 0 success, 2 bad usage, 1 any other failure (one line on stderr).");

    const std::vector<Command> commands = registered_commands();
    std::vector<CLI::App*> subcommands;
    std::string names;
    for (const Command& command : commands) {
        CLI::App* sub = command.add(app);
        sub->footer("Exit status: 0 success, 2 bad usage, 1 any other failure (one line on stderr).");
        subcommands.push_back(sub);
        names += (names.empty() ? "" : ", ") + command.name;
    }

    std::string where = "boxwood";
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        const auto parsed = app.get_subcommands();
        if (!parsed.empty()) return fail(where + " " + parsed.front()->get_name(), e.what(), exit_usage, true);
        // No subcommand recognised: name the word that should have been one.
        if (argc > 1 && argv[1][0] != '-')
            return fail(where, "unknown subcommand '" + std::string(argv[1]) + "' (expected " + names + ")",
                        exit_usage, true);
        if (argc > 1)
            return fail(where, "unknown option '" + std::string(argv[1]) + "' (options follow the subcommand)",
                        exit_usage, true);
        return fail(where, e.what(), exit_usage, true);
    }

    if (parse_only) return 0;
    try {
        for (std::size_t i = 0; i < commands.size(); ++i) {
            if (!subcommands[i]->parsed()) continue;
            where += " " + commands[i].name;
            return commands[i].run();
        }
        return fail(where, "no subcommand given (expected " + names + ")", exit_usage, true);
    } catch (const InvalidArgument& e) {
        return fail(where, e.what(), exit_usage, true);
    } catch (const Error& e) {
        return fail(where, e.what(), exit_failure);
    } catch (const std::bad_alloc&) {
        return fail(where, "out of memory", exit_failure);
    }
}

}  // namespace

namespace boxwood::cli {

namespace {
std::vector<Command>& registry() {
    static std::vector<Command> commands;  // function-local: safe from static init order
    return commands;
}
}  // namespace

bool register_command(Command command) {
    registry().push_back(std::move(command));
    return true;
}

std::vector<Command> registered_commands() {
    std::vector<Command> sorted = registry();
    std::sort(sorted.begin(), sorted.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
    return sorted;
}

int run_app(int argc, char** argv, bool parse_only) {
    // Nothing escapes: a user sees one line and a status, never a crash or a stack trace.
    try {
        return run(argc, argv, parse_only);
    } catch (const std::exception& e) {
        return fail("boxwood", std::string("internal error: ") + e.what(), exit_failure);
    } catch (...) {
        return fail("boxwood", "internal error: unknown exception", exit_failure);
    }
}

}  // namespace boxwood::cli

