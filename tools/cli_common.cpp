#include "cli_common.h"

#include <cstdio>
#include <functional>
#include <iostream>
#include <sstream>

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
    app.add_option("--builder", args.builder, "BVH builder: " + join_names(bvh_builder_names()))
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--leaf-size", args.leaf_size,
                   "BVH leaf size: median builders split while a node holds more triangles; "
                   "SAH builders also stop when no split beats the leaf")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--bins", args.bins, "Bins per axis for binned-sah (2..256)")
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
    app.add_option("--bvh-width", args.bvh_width,
                   "BVH children per node: 2 (binary), 4, 8 (wide, SIMD node tests); 0 = auto: 8 with "
                   "the iterative kernel and distance order, else 2")
        ->capture_default_str()
        ->group(accel_group);
    app.add_option("--isa", args.isa,
                   "Wide BVH node test: auto (the fastest this CPU has), scalar, avx2, avx512")
        ->capture_default_str()
        ->group(accel_group);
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
    check_field("--sah-traversal-cost", args.sah_traversal_cost,
                [&](BuildOptions& o) { o.sah_traversal_cost = args.sah_traversal_cost; });
    check_field("--sah-intersection-cost", args.sah_intersection_cost,
                [&](BuildOptions& o) { o.sah_intersection_cost = args.sah_intersection_cost; });
    check_field("--threads", args.threads, [&](BuildOptions& o) { o.threads = args.threads; });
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
    options.sah_traversal_cost = args.sah_traversal_cost;
    options.sah_intersection_cost = args.sah_intersection_cost;
    options.threads = args.threads;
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
