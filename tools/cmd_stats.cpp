// `boxwood stats [SCENE] [accelerator options] [--json]`
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "boxwood/accel/accel.h"
#include "boxwood/geometry/procedural.h"
#include "boxwood/io/import.h"
#include "commands.h"

namespace boxwood::cli {

CLI::App* add_stats_command(CLI::App& app, StatsArgs& args) {
    CLI::App* cmd = app.add_subcommand(
        "stats",
        "Build an accelerator over a scene and report its statistics (triangles, nodes, leaves, "
        "depth, SAH cost, bytes, build time). With no SCENE, uses the built-in procedural scene "
        "(spheres on a ground grid, about 20k triangles).");
    cmd->add_option("SCENE", args.scene,
                    "Scene file: .obj, .ply, .gltf or .glb (default: the built-in scene)")
        ->check([](const std::string& path) {
            return path.empty() ? std::string("empty scene path (omit SCENE for the built-in scene)") : std::string();
        });
    cmd->add_flag("--json", args.json, "Print one JSON object on stdout and nothing else");
    cmd->add_flag("-q,--quiet", args.quiet, "No log lines on stderr (errors are still reported)");
    add_accel_options(*cmd, args.accel);
    add_limit_options(*cmd, args.limits);
    return cmd;
}

int run_stats(const StatsArgs& args) {
    const BuildOptions options = to_build_options(args.accel);

    auto start = std::chrono::steady_clock::now();
    const Scene scene = args.scene.empty() ? make_builtin_scene() : load_scene(args.scene, args.limits);
    const std::vector<Triangle> triangles = scene.triangles();
    const double load_ms = ms_since(start);
    const std::string scene_name = args.scene.empty() ? "built-in" : args.scene;
    // Logs go to stderr, so with --json stdout still carries the object only.
    log_line(args.quiet, "loaded " + scene_name + ": " + std::to_string(triangles.size()) + " triangles");

    const std::unique_ptr<Accel> accel = build_accel(triangles, options);
    const AccelStats stats = accel->stats();
    const bool is_bvh = stats.accel == "bvh";
    const bool is_space = stats.accel == "grid" || stats.accel == "octree";
    const double bytes_per_triangle = stats.triangles ? double(stats.bytes) / double(stats.triangles) : 0.0;

    if (args.json) {
        nlohmann::ordered_json j;
        j["scene"] = scene_name;
        j["triangles"] = stats.triangles;
        j["degenerate"] = stats.degenerate;
        j["accel"] = stats.accel;
        j["builder"] = stats.builder;
        j["leaf_size"] = options.leaf_size;
        j["bins"] = options.bins;
        j["sah_traversal_cost"] = options.sah_traversal_cost;
        j["sah_intersection_cost"] = options.sah_intersection_cost;
        j["order"] = to_string(options.order);
        j["kernel"] = to_string(options.kernel);
        if (is_bvh) {
            j["width"] = stats.width;
            j["isa"] = stats.isa;
        }
        j["triangle_test"] = to_string(options.triangle_test);
        j["threads"] = options.threads;
        j["load_ms"] = load_ms;
        j["build_ms"] = stats.build_ms;
        j["sah_cost"] = stats.sah_cost;
        j["nodes"] = stats.nodes;
        j["leaves"] = stats.leaves;
        j["max_depth"] = stats.max_depth;
        j["bytes"] = stats.bytes;
        j["bytes_per_triangle"] = bytes_per_triangle;
        if (stats.references > 0) j["references"] = stats.references;
        if (stats.builder == "sbvh") j["sbvh_budget"] = options.sbvh_budget;
        if (stats.accel == "kdtree") {
            j["kd_max_depth"] = options.kd_max_depth;
            j["kd_max_refs"] = options.kd_max_references;
            j["kd_empty_bonus"] = options.kd_empty_bonus;
            j["reference_limit_leaves"] = stats.reference_limit_leaves;
        }
        if (stats.depth_limit > 0) {
            j["depth_limit"] = stats.depth_limit;
            j["depth_limit_leaves"] = stats.depth_limit_leaves;
        }
        if (is_space) {  // grid and octree: cells, references and the caps that bound them
            j["reference_cap"] = stats.reference_cap;
            j["capped"] = stats.capped;
            j["empty_leaves"] = stats.empty_leaves;
            j["max_references"] = options.max_references;
            if (stats.accel == "grid") {
                j["resolution"] = {stats.resolution[0], stats.resolution[1], stats.resolution[2]};
                j["grid_lambda"] = options.grid_lambda;
                j["grid_max_resolution"] = options.grid_max_resolution;
            } else {
                j["octree_leaf_size"] = options.octree_leaf_size;
                j["octree_max_depth"] = options.octree_max_depth;
            }
        }
        std::cout << j.dump(2) << '\n';
        return 0;
    }

    const auto row = [](const char* key, const std::string& value) {
        std::printf("  %-20s %s\n", key, value.c_str());
    };
    const auto num = [](const char* format, double value) {
        char buf[64];
        std::snprintf(buf, sizeof buf, format, value);
        return std::string(buf);
    };
    std::printf("%s\n", scene_name.c_str());
    row("triangles", std::to_string(stats.triangles));
    row("degenerate", std::to_string(stats.degenerate));
    row("accel", stats.accel);
    if (is_bvh) {
        row("builder", stats.builder);
        row("leaf size", std::to_string(options.leaf_size));
        row("width", std::to_string(stats.width));
        row("isa", stats.isa);
    } else if (stats.accel == "bih") {
        row("leaf size", std::to_string(options.leaf_size));
    }
    row("load", num("%.1f ms", load_ms));
    row("build", num("%.1f ms", stats.build_ms));
    row("SAH cost", num("%.3f", stats.sah_cost));
    row("nodes", std::to_string(stats.nodes));
    row("leaves", std::to_string(stats.leaves));
    row("max depth", std::to_string(stats.max_depth));
    row("bytes", std::to_string(stats.bytes) + num(" (%.1f per triangle)", bytes_per_triangle));
    if (stats.references > 0)
        row("references", std::to_string(stats.references) +
                              num(" (%.2f per triangle)", stats.triangles ? double(stats.references) / double(stats.triangles) : 0.0));
    if (stats.depth_limit > 0)
        row("depth limit", std::to_string(stats.depth_limit) + " (" + std::to_string(stats.depth_limit_leaves) +
                               " leaves made there)");
    if (stats.accel == "kdtree")
        row("reference limit", num("%g per triangle", options.kd_max_references) + " (" +
                                   std::to_string(stats.reference_limit_leaves) + " leaves made there)");
    if (is_space) {
        if (stats.accel == "grid")
            row("resolution", std::to_string(stats.resolution[0]) + " x " + std::to_string(stats.resolution[1]) +
                                  " x " + std::to_string(stats.resolution[2]));
        row("empty leaves", std::to_string(stats.empty_leaves));
        row("reference cap", std::to_string(stats.reference_cap) + (stats.capped ? " (a cap or the depth limit was reached)" : ""));
    }
    return 0;
}

namespace {
StatsArgs stats_args;
const bool stats_registered = register_command(
    {"stats", [](CLI::App& app) { return add_stats_command(app, stats_args); },
     [] { return run_stats(stats_args); }});
}  // namespace

}  // namespace boxwood::cli
