#include "cli_common.h"

#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <iostream>
#include <sstream>
#include <system_error>

#include "boxwood/core/byte_size.h"
#include "boxwood/core/error.h"
#include "boxwood/core/strings.h"

namespace boxwood::cli {

namespace {

/// Runs `check`, prefixing any InvalidArgument it throws with the option's name.
void with_option(const std::string& option, const std::function<void()>& check) {
    try {
        check();
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(option + ": " + e.what());
    }
}

/// Validates one field on otherwise default options, so the library's own range rules decide
/// and the message can still name the option that broke them.
template <typename T>
void check_field(const std::string& option, T value, const std::function<void(BuildOptions&)>& set) {
    BuildOptions probe;
    set(probe);
    std::ostringstream shown;
    shown << value;
    with_option(option + " " + shown.str(), [&] { probe.validate(); });
}

}  // namespace

void add_accel_options(CLI::App& app, AccelArgs& args) {
    const std::string accel_group = "Accelerator";
    app.add_option("--accel", args.accel, "Acceleration structure: " + join_names(accel_names()))
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--builder", args.builder,
                   "BVH builder: " + join_names(bvh_builder_names()) + " (other structures ignore it)")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--leaf-size", args.leaf_size,
                   "BVH leaf size: median builders split while a node holds more triangles; "
                   "SAH builders also stop when no split beats the leaf. BIH: the same as median")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--bins", args.bins, "Bins per axis for binned-sah and sbvh (2..256)")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--sbvh-budget", args.sbvh_budget,
                   "sbvh: at most this many leaf references per triangle (1..4); spatial splits stop "
                   "where a node's share of it is used up")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--order", args.order,
                   "BVH traversal child order: distance, split-axis-sign, centroid-axis")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--kernel", args.kernel, "BVH traversal kernel: iterative, recursive")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--triangle-test", args.triangle_test,
                   "Ray-triangle test: watertight, moller-trumbore")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--sah-traversal-cost", args.sah_traversal_cost,
                   "SAH builders: cost of one node traversal (build only; the reported sah_cost "
                   "always uses 1)")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--sah-intersection-cost", args.sah_intersection_cost,
                   "SAH builders: cost of one triangle test (build only; the reported sah_cost "
                   "always uses 1)")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--threads", args.threads, "Threads for building and tracing; 0 = all cores")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--kd-max-depth", args.kd_max_depth,
                   "kdtree: depth cap 1..64; 0 = 8 + 1.3 log2(triangles), at most 64")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--kd-max-refs", args.kd_max_refs,
                   "kdtree: cap on triangle references over all leaves, per triangle (1..1000); "
                   "a split that would exceed it makes a leaf")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--kd-empty-bonus", args.kd_empty_bonus,
                   "kdtree: SAH discount [0, 1) for a split that cuts off empty space")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--bvh-width", args.bvh_width,
                   "BVH children per node: 2 (binary), 4, 8 (wide, SIMD node tests); 0 = auto: 8 with "
                   "the iterative kernel and distance order, else 2")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--isa", args.isa,
                   "Wide BVH node test: auto (the fastest this CPU has), scalar, avx2, avx512")
        ->capture_default_str()
        ->group(accel_group);
    add_space_options(app, args);
}

void add_space_options(CLI::App& app, AccelArgs& args) {
    const std::string group = "Accelerator";
    app.add_option("--grid-lambda", args.grid_lambda,
                   "grid: cell density, about lambda x triangles cells in all (0.01..1000)")
        ->capture_default_str()
        ->group(group);
    app.add_option("--grid-max-resolution", args.grid_max_resolution, "grid: at most this many cells per axis (1..4096)")
        ->capture_default_str()
        ->group(group);
    app.add_option("--max-references", args.max_references,
                   "grid, octree: at most this many triangle references per triangle in all cells "
                   "(1..1024); the grid lowers its resolution, the octree stops splitting")
        ->capture_default_str()
        ->group(group);
    app.add_option("--octree-leaf-size", args.octree_leaf_size,
                   "octree: split a cell while it holds more triangles (1..1024)")
        ->capture_default_str()
        ->group(group);
    app.add_option("--octree-max-depth", args.octree_max_depth, "octree: deepest cell level, root = 0 (0..32)")
        ->capture_default_str()
        ->group(group);
}

void add_limit_options(CLI::App& app, ImportLimits& limits) {
    app.add_option("--max-triangles", limits.max_triangles,
                   "Refuse scenes with more triangles than this (checked before they are allocated)")
        ->capture_default_str()
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 40))
        ->group("Limits");
    app.add_option_function<std::string>(
           "--max-memory",
           [&limits](const std::string& text) {
               const std::optional<std::uint64_t> bytes = parse_byte_size(text);
               if (!bytes)
                   throw CLI::ValidationError("--max-memory " + text +
                                              ": expected a size in bytes with an optional K, M, G or T "
                                              "(powers of 1024), e.g. 512M or 8G");
               limits.max_memory = *bytes;
           },
           "Memory limit, in bytes or with K, M, G, T (e.g. 8G), checked against estimates before anything "
               "is allocated: a scene file's triangles (" +
               std::to_string(ImportLimits::bytes_per_triangle) +
               " bytes each, the default BVH build's peak), a rays file with its hits (raycast: and the scene), "
               "a render's image buffers (at most half of it), bench's rays. Default: this machine's memory (" +
               format_bytes(double(ImportLimits::physical_memory())) + ")")
        ->type_name("SIZE")
        ->group("Limits");
}

std::string memory_excess(double bytes, const ImportLimits& limits) {
    if (bytes <= double(limits.max_memory)) return "";
    return "need about " + format_bytes(bytes) + ", more than the memory limit of " +
           format_bytes(double(limits.max_memory)) + " (raise it with --max-memory)";
}

void check_rays_file_fits(const std::string& path, double bytes_per_ray, double other_bytes, const std::string& what,
                          const ImportLimits& limits) {
    std::error_code ec;
    const std::uintmax_t records = std::filesystem::file_size(path, ec) / sizeof(Ray);
    if (ec) return;
    const std::string excess = memory_excess(double(records) * bytes_per_ray + other_bytes, limits);
    if (!excess.empty()) throw IoError(path + ": " + std::to_string(records) + " rays " + what + " " + excess);
}

BuildOptions to_build_options(const AccelArgs& args) {
    // Names first: the library's own check, whose message lists the accepted values.
    with_option("--accel", [&] {
        BuildOptions probe;
        probe.accel = args.accel;
        probe.validate();
    });
    with_option("--builder", [&] {
        BuildOptions probe;
        probe.accel = args.accel;  // only the BVH has builders; other structures ignore the name
        probe.builder = args.builder;
        probe.validate();
    });
    BuildOptions options;
    options.accel = args.accel;
    options.builder = args.builder;
    with_option("--order", [&] { options.order = parse_traversal_order(args.order); });
    with_option("--kernel", [&] { options.kernel = parse_traversal_kernel(args.kernel); });
    with_option("--triangle-test", [&] { options.triangle_test = parse_triangle_test(args.triangle_test); });
    with_option("--isa", [&] {
        options.isa = parse_simd_isa(args.isa);
        BuildOptions probe;
        probe.isa = options.isa;
        probe.validate();
    });

    check_field("--leaf-size", args.leaf_size, [&](BuildOptions& o) { o.leaf_size = args.leaf_size; });
    check_field("--bins", args.bins, [&](BuildOptions& o) { o.bins = args.bins; });
    check_field("--sbvh-budget", args.sbvh_budget, [&](BuildOptions& o) { o.sbvh_budget = args.sbvh_budget; });
    check_field("--sah-traversal-cost", args.sah_traversal_cost,
                [&](BuildOptions& o) { o.sah_traversal_cost = args.sah_traversal_cost; });
    check_field("--sah-intersection-cost", args.sah_intersection_cost,
                [&](BuildOptions& o) { o.sah_intersection_cost = args.sah_intersection_cost; });
    check_field("--threads", args.threads, [&](BuildOptions& o) { o.threads = args.threads; });
    check_field("--kd-max-depth", args.kd_max_depth, [&](BuildOptions& o) { o.kd_max_depth = args.kd_max_depth; });
    check_field("--kd-max-refs", args.kd_max_refs, [&](BuildOptions& o) { o.kd_max_references = args.kd_max_refs; });
    check_field("--kd-empty-bonus", args.kd_empty_bonus,
                [&](BuildOptions& o) { o.kd_empty_bonus = args.kd_empty_bonus; });
    check_field("--grid-lambda", args.grid_lambda, [&](BuildOptions& o) { o.grid_lambda = args.grid_lambda; });
    check_field("--grid-max-resolution", args.grid_max_resolution,
                [&](BuildOptions& o) { o.grid_max_resolution = args.grid_max_resolution; });
    check_field("--max-references", args.max_references,
                [&](BuildOptions& o) { o.max_references = args.max_references; });
    check_field("--octree-leaf-size", args.octree_leaf_size,
                [&](BuildOptions& o) { o.octree_leaf_size = args.octree_leaf_size; });
    check_field("--octree-max-depth", args.octree_max_depth,
                [&](BuildOptions& o) { o.octree_max_depth = args.octree_max_depth; });
    options.grid_lambda = args.grid_lambda;
    options.grid_max_resolution = args.grid_max_resolution;
    options.max_references = args.max_references;
    options.octree_leaf_size = args.octree_leaf_size;
    options.octree_max_depth = args.octree_max_depth;
    options.width = args.bvh_width;
    with_option("--bvh-width " + std::to_string(args.bvh_width), [&] {
        BuildOptions probe;  // the width with the kernel and order it must go with
        probe.width = options.width;
        probe.kernel = options.kernel;
        probe.order = options.order;
        probe.validate();
    });
    options.leaf_size = args.leaf_size;
    options.bins = args.bins;
    options.sbvh_budget = args.sbvh_budget;
    options.sah_traversal_cost = args.sah_traversal_cost;
    options.sah_intersection_cost = args.sah_intersection_cost;
    options.threads = args.threads;
    options.kd_max_depth = args.kd_max_depth;
    options.kd_max_references = args.kd_max_refs;
    options.kd_empty_bonus = args.kd_empty_bonus;
    // Any rule that involves several fields at once.
    options.validate();
    return options;
}

double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void log_line(bool quiet, const std::string& message) {
    if (!quiet) std::cerr << "boxwood: " << message << '\n';
}

std::string one_line(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '\n' || c == '\r' || c == '\t') {
            out += ' ';
        } else if (byte < 0x20 || byte == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", byte);
            out += buf;
        } else {
            out += c;
        }
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
}

}  // namespace boxwood::cli
