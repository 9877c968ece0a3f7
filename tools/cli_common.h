#pragma once
/// \file cli_common.h
/// Pieces every `boxwood` subcommand shares: the accelerator options, their validation,
/// timing and stderr logging.
#include <chrono>
#include <string>

#include <CLI/CLI.hpp>

#include "boxwood/accel/accel.h"
#include "boxwood/io/import.h"

namespace boxwood::cli {

/// Accelerator options as typed on the command line (names stay strings until validated,
/// so that the error can name the option and the value).
struct AccelArgs {
    std::string accel = "bvh";
    std::string builder = "binned-sah";
    int leaf_size = 4;
    int bins = 32;
    float sbvh_budget = 1.3f;
    std::string order = "distance";
    std::string kernel = "iterative";
    std::string triangle_test = "watertight";
    float sah_traversal_cost = 1.0f;
    float sah_intersection_cost = 1.0f;
    int threads = 0;
    int kd_max_depth = 0;
    float kd_max_refs = 8.0f;
    float kd_empty_bonus = 0.2f;
    float grid_lambda = 4.0f;       ///< grid and octree options: see add_space_options
    int grid_max_resolution = 512;
    int max_references = 32;
    int octree_leaf_size = 8;
    int octree_max_depth = 24;
    int bvh_width = 0;
    std::string isa = "auto";
};

/// Adds --accel, --builder, --leaf-size, --bins, --sbvh-budget, --order, --kernel, --triangle-test,
/// --sah-traversal-cost, --sah-intersection-cost, --threads, --bvh-width, --isa, the kD-tree's
/// --kd-max-depth, --kd-max-refs and --kd-empty-bonus, and the grid/octree options to `app`.
void add_accel_options(CLI::App& app, AccelArgs& args);

/// Adds the grid and octree options (--grid-lambda, --grid-max-resolution, --max-references,
/// --octree-leaf-size, --octree-max-depth); add_accel_options includes them.
void add_space_options(CLI::App& app, AccelArgs& args);

/// Converts and validates the options. Throws InvalidArgument whose message starts with the
/// offending option ("--accel: unknown accelerator 'foo' (expected brute, bvh, kdtree, bih)").
BuildOptions to_build_options(const AccelArgs& args);

/// Adds --max-triangles and --max-memory (the caps against hostile or mistaken input) to `app`.
void add_limit_options(CLI::App& app, ImportLimits& limits);

/// "need about X, more than the memory limit of Y (raise it with --max-memory)" when `bytes`
/// exceed limits.max_memory; empty when they fit. Callers prefix what needs them.
std::string memory_excess(double bytes, const ImportLimits& limits);

/// Throws IoError "FILE: N rays with their hits[ and the scene] need about ..." when a rays file's
/// records, `bytes_per_ray` each, plus `other_bytes` exceed the limit; before the file is read.
/// A file that cannot be sized is left to the reader's own error.
void check_rays_file_fits(const std::string& path, double bytes_per_ray, double other_bytes, const std::string& what,
                          const ImportLimits& limits);

/// Milliseconds since `start`.
double ms_since(std::chrono::steady_clock::time_point start);

/// Writes "boxwood: MESSAGE" to stderr unless `quiet`.
void log_line(bool quiet, const std::string& message);

/// `text` made safe for a one-line message: newlines, tabs and other control bytes become
/// spaces or \xNN escapes (file content quoted in an error must not break the line).
std::string one_line(const std::string& text);

}  // namespace boxwood::cli
