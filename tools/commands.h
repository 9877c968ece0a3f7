#pragma once
/// \file commands.h
/// The `boxwood` subcommands: each registers its options on the top-level app and runs after
/// parsing. One file per subcommand (cmd_<name>.cpp).
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.h"

namespace boxwood::cli {

/// One subcommand. Each cmd_<name>.cpp registers itself at start-up (register_command), so
/// adding a subcommand touches no other file.
struct Command {
    std::string name;
    std::function<CLI::App*(CLI::App&)> add;  ///< adds the subcommand and its options
    std::function<int()> run;                 ///< runs it after parsing; throws boxwood::Error
};

/// Every registered subcommand, sorted by name.
std::vector<Command> registered_commands();
/// Registers a subcommand; returns true (for use as a static initialiser).
bool register_command(Command command);

/// Options of `boxwood raycast`.
struct RaycastArgs {
    std::string scene;
    std::string rays;
    std::string out;
    bool any_hit = false;
    bool quiet = false;
    bool no_packets = false;  ///< every ray alone, not coherent runs of 16 as packets
    AccelArgs accel;
    ImportLimits limits;
};

/// Options of `boxwood stats`.
struct StatsArgs {
    std::string scene;  ///< empty: the built-in procedural scene
    bool json = false;
    bool quiet = false;
    AccelArgs accel;
    ImportLimits limits;
};

/// Registers `raycast` on `app`; returns the subcommand so main can tell which one ran.
CLI::App* add_raycast_command(CLI::App& app, RaycastArgs& args);
/// Runs `raycast`: load, build, trace, write. Throws boxwood::Error on failure.
int run_raycast(const RaycastArgs& args);

/// Registers `stats` on `app`.
CLI::App* add_stats_command(CLI::App& app, StatsArgs& args);
/// Runs `stats`: load (or generate), build, report. Throws boxwood::Error on failure.
int run_stats(const StatsArgs& args);

}  // namespace boxwood::cli
