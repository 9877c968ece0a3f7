// `boxwood bench [SCENE] [--accel NAME|all] [--builder NAME|all] [--vs embree] [--threads N]
//                [--rays FILE [--any-hit]] [--width W --height H] [--reps N] [--json] ...`
// Thin over the harness in bench/harness (boxwood_bench_harness); registered only when that
// library is built.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench_harness.h"
#include "boxwood/core/error.h"
#include "boxwood/core/strings.h"
#include "commands.h"

namespace boxwood::cli {

namespace {

struct BenchArgs {
    std::string scene;
    std::string accel = "bvh";
    std::string builder = "binned-sah";
    std::string variants = "all";
    std::string vs;
    std::string threads;  ///< empty: 1 and all cores
    std::string rays;
    bool any_hit = false;
    int width = 1024, height = 1024;
    int reps = 5;
    double warmup = 0.2;
    std::uint64_t seed = 1;
    bool json = false, quiet = false, build_only = false;
    std::string eye, target, up, light, cameras;
    std::optional<float> fov_deg;
    std::uint64_t synthetic = 0;
    std::uint64_t check_rays = 1000;
    ImportLimits limits;
    AccelArgs accel_args;  ///< leaf size, bins, triangle test, SAH costs (validated by the CLI helpers)
};

std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

Vec3 parse_vec(const std::string& option, const std::string& text) {
    Vec3 v;
    char tail;
    if (std::sscanf(text.c_str(), "%f,%f,%f%c", &v.x, &v.y, &v.z, &tail) != 3 || !is_finite(v))
        throw InvalidArgument(option + ": expected three finite numbers X,Y,Z, got '" + text + "'");
    return v;
}

/// NAME, a comma-separated list, or `all` (every name in `known`); checked by the caller.
std::vector<std::string> parse_names(const std::string& text, const std::vector<std::string>& known) {
    return text == "all" ? known : split(text);
}

BenchArgs bench_args;

CLI::App* add_bench_command(CLI::App& app, BenchArgs& args) {
    CLI::App* cmd = app.add_subcommand(
        "bench",
        "Benchmark boxwood's accelerators (and Embree with --vs embree) side by side on the same rays: "
        "primary (one per pixel centre), diffuse (a cosine-weighted bounce from each hit) and shadow "
        "(any hit towards a point light above the scene) rays, or a ray file. Every system is checked "
        "against brute force before it is timed; reports build ms, SAH cost, bytes, Mrays/s (median of "
        "--reps passes after a warm-up) on 1 and on all threads, and nodes/triangles per ray. With no "
        "SCENE, uses the built-in scene.");
    cmd->add_option("SCENE", args.scene, "Scene file: .obj, .ply, .gltf or .glb (default: the built-in scene)");
    cmd->add_option("--accel", args.accel, "Accelerators: " + join_names(accel_names()) + ", a comma list, or all")
        ->capture_default_str();
    cmd->add_option("--builder", args.builder, "BVH builders: a name, a comma list, or all")->capture_default_str();
    cmd->add_option("--variants", args.variants,
                    "Extra rows besides each builder's fast kernel (the binary BVH's iterative and recursive "
                    "kernels, each other child order, every other wide width x ISA): all (every builder), "
                    "default-builder (binned-sah only), none")
        ->capture_default_str();
    cmd->add_option("--vs", args.vs, "Also benchmark another system: embree");
    cmd->add_option("--threads", args.threads,
                    "Thread counts: N, a comma list (1,2), 0 or all = all cores (default: 1 and all cores)");
    cmd->add_option("--rays", args.rays, "Time this .rays file (workload 'file') instead of the generated rays");
    cmd->add_flag("--any-hit", args.any_hit, "With --rays: occlusion queries instead of closest hits");
    cmd->add_option("--width", args.width, "Primary image width (rays per row)")->capture_default_str();
    cmd->add_option("--height", args.height, "Primary image height")->capture_default_str();
    cmd->add_option("--reps", args.reps, "Timed repetitions (median, min, max) after one warm-up pass")
        ->capture_default_str();
    cmd->add_option("--warmup", args.warmup,
                    "Warm-up per row and workload: at least one pass and this many seconds")
        ->capture_default_str();
    cmd->add_option("--seed", args.seed, "Seed of the diffuse directions")->capture_default_str();
    cmd->add_option("--eye", args.eye, "Camera position X,Y,Z (with --target; default: cameras.json, glTF, framing)");
    cmd->add_option("--target", args.target, "Camera target X,Y,Z");
    cmd->add_option("--up", args.up, "Camera up X,Y,Z (default 0,1,0)");
    cmd->add_option("--fov", args.fov_deg, "Vertical field of view in degrees");
    cmd->add_option("--cameras", args.cameras,
                    "Camera list (cameras.json format); default: cameras.json beside the scene or one folder up");
    cmd->add_option("--light", args.light,
                    "Shadow light X,Y,Z (default: above the bounds' centre, half a diagonal over the top)");
    cmd->add_option("--synthetic", args.synthetic,
                    "Use N random triangles in the unit cube instead of a scene (for build-time scaling)");
    cmd->add_flag("--build-only", args.build_only, "Only build: build ms, SAH cost, bytes (no rays)");
    cmd->add_option("--check-rays", args.check_rays, "Rays per workload checked against brute force (at most)")
        ->capture_default_str();
    cmd->add_option("--leaf-size", args.accel_args.leaf_size, "BVH leaf size")->capture_default_str();
    cmd->add_option("--bins", args.accel_args.bins, "Bins per axis for binned-sah and sbvh (2..256)")
        ->capture_default_str();
    cmd->add_option("--sbvh-budget", args.accel_args.sbvh_budget, "sbvh: leaf references per triangle cap (1..4)")
        ->capture_default_str();
    cmd->add_option("--kd-max-depth", args.accel_args.kd_max_depth, "kdtree: depth cap 1..64 (0 = auto)")
        ->capture_default_str();
    cmd->add_option("--kd-max-refs", args.accel_args.kd_max_refs, "kdtree: references per triangle cap (1..1000)")
        ->capture_default_str();
    cmd->add_option("--kd-empty-bonus", args.accel_args.kd_empty_bonus, "kdtree: empty-space SAH bonus [0, 1)")
        ->capture_default_str();
    cmd->add_option("--triangle-test", args.accel_args.triangle_test,
                    "boxwood's ray-triangle test: watertight, moller-trumbore")
        ->capture_default_str();
    add_space_options(*cmd, args.accel_args);
    add_limit_options(*cmd, args.limits);
    cmd->add_option("--bvh-width", args.accel_args.bvh_width,
                    "Width of the fast BVH row: 0 = auto (8), 2, 4, 8 (variant rows cover the others)")
        ->capture_default_str();
    cmd->add_option("--isa", args.accel_args.isa,
                    "ISA of the fast wide-BVH row: auto, scalar, avx2, avx512 (the CPU must have it)")
        ->capture_default_str();
    cmd->add_flag("--json", args.json, "Print one JSON object on stdout and nothing else");
    cmd->add_flag("-q,--quiet", args.quiet, "No progress lines on stderr (errors are still reported)");
    return cmd;
}

bench::BenchConfig to_config(const BenchArgs& args) {
    bench::BenchConfig cfg;
    cfg.scene = args.scene;
    cfg.limits = args.limits;
    cfg.synthetic = args.synthetic;
    if (!args.scene.empty() && args.synthetic > 0)
        throw InvalidArgument("--synthetic: give either SCENE or --synthetic N, not both");
    if (args.synthetic > 100'000'000ull)
        throw InvalidArgument("--synthetic " + std::to_string(args.synthetic) + ": at most 100000000 triangles");
    if (args.synthetic > args.limits.max_triangles)
        throw InvalidArgument("--synthetic " + std::to_string(args.synthetic) + ": more than --max-triangles " +
                              std::to_string(args.limits.max_triangles));
    if (const std::string excess = memory_excess(
            double(args.synthetic) * double(ImportLimits::bytes_per_triangle), args.limits);
        !excess.empty())
        throw InvalidArgument("--synthetic " + std::to_string(args.synthetic) + ": the triangles " + excess);

    // Names: each accelerator and builder goes through the shared validation for its message.
    cfg.accels = parse_names(args.accel, accel_names());
    cfg.builders = parse_names(args.builder, bvh_builder_names());
    if (cfg.accels.empty()) throw InvalidArgument("--accel: no accelerator given");
    if (cfg.builders.empty()) throw InvalidArgument("--builder: no builder given");
    AccelArgs probe = args.accel_args;
    for (const auto& a : cfg.accels) {
        probe.accel = a;
        to_build_options(probe);
    }
    probe.accel = "bvh";
    for (const auto& b : cfg.builders) {
        probe.builder = b;
        to_build_options(probe);
    }
    cfg.base = to_build_options(probe);

    if (args.variants == "all") cfg.variants = bench::Variants::all;
    else if (args.variants == "default-builder") cfg.variants = bench::Variants::default_builder;
    else if (args.variants == "none") cfg.variants = bench::Variants::none;
    else throw InvalidArgument("--variants: unknown value '" + args.variants + "' (expected all, default-builder, none)");

    if (!args.vs.empty() && args.vs != "embree")
        throw InvalidArgument("--vs: unknown system '" + args.vs + "' (expected embree)");
    cfg.vs_embree = args.vs == "embree";

    const int all_cores = int(std::max(1u, std::thread::hardware_concurrency()));
    if (args.threads.empty()) {
        cfg.threads = {1};
        if (all_cores > 1) cfg.threads.push_back(all_cores);
    } else {
        for (const std::string& t : split(args.threads)) {
            int n = 0;
            if (t == "all") {
                n = all_cores;
            } else {
                char* end = nullptr;
                const long v = std::strtol(t.c_str(), &end, 10);
                if (*end != '\0' || v < 0 || v > 1024)
                    throw InvalidArgument("--threads: expected thread counts 0..1024 or all, got '" + args.threads + "'");
                n = v == 0 ? all_cores : int(v);
            }
            if (std::find(cfg.threads.begin(), cfg.threads.end(), n) == cfg.threads.end()) cfg.threads.push_back(n);
        }
        if (cfg.threads.empty()) throw InvalidArgument("--threads: no thread count given");
    }

    if (args.any_hit && args.rays.empty()) throw InvalidArgument("--any-hit: only with --rays FILE");
    cfg.rays_file = args.rays;
    cfg.any_hit = args.any_hit;
    if (args.width < 1 || args.width > 16384)
        throw InvalidArgument("--width " + std::to_string(args.width) + ": expected 1..16384");
    if (args.height < 1 || args.height > 16384)
        throw InvalidArgument("--height " + std::to_string(args.height) + ": expected 1..16384");
    if (args.reps < 1 || args.reps > 1000) throw InvalidArgument("--reps " + std::to_string(args.reps) + ": expected 1..1000");
    if (args.check_rays < 1) throw InvalidArgument("--check-rays: expected at least 1");
    // The rays must fit before they are made or read: each with its reference hit and a system's
    // (three workloads of width x height rays, or the file's). --build-only makes none.
    constexpr double bytes_per_ray = sizeof(Ray) + 2 * sizeof(Hit);
    if (!args.build_only && args.rays.empty()) {
        const std::string excess =
            memory_excess(3.0 * double(args.width) * double(args.height) * bytes_per_ray, args.limits);
        if (!excess.empty())
            throw InvalidArgument("--width " + std::to_string(args.width) + " --height " +
                                  std::to_string(args.height) + ": the rays " + excess);
    } else if (!args.build_only) {
        check_rays_file_fits(args.rays, bytes_per_ray, 0.0, "with their hits", args.limits);
    }
    cfg.width = args.width;
    cfg.height = args.height;
    cfg.reps = args.reps;
    if (!(args.warmup >= 0.0 && args.warmup <= 60.0))
        throw InvalidArgument("--warmup " + std::to_string(args.warmup) + ": expected 0..60 seconds");
    cfg.warmup_seconds = args.warmup;
    cfg.seed = args.seed;
    cfg.build_only = args.build_only;
    cfg.check_rays = args.check_rays;

    if (!args.eye.empty()) cfg.eye = parse_vec("--eye", args.eye);
    if (!args.target.empty()) cfg.target = parse_vec("--target", args.target);
    if (cfg.eye.has_value() != cfg.target.has_value())
        throw InvalidArgument(std::string(cfg.eye ? "--eye" : "--target") + ": give --eye and --target together");
    if (!args.up.empty()) cfg.up = parse_vec("--up", args.up);
    if (args.fov_deg) {
        if (!(*args.fov_deg > 0.0f && *args.fov_deg < 180.0f))
            throw InvalidArgument("--fov " + std::to_string(*args.fov_deg) + ": expected 0 < fov < 180");
        cfg.fov_deg = *args.fov_deg;
    }
    if (!args.light.empty()) cfg.light = parse_vec("--light", args.light);
    cfg.cameras_file = args.cameras;
    cfg.quiet = args.quiet;
    return cfg;
}

int run_bench(const BenchArgs& args) {
    const bench::BenchConfig cfg = to_config(args);
    if (cfg.vs_embree && !bench::embree_available() && !args.quiet)
        std::cerr << "boxwood bench: built WITHOUT Embree: --vs embree gives no embree rows "
                     "(install libembree-dev and configure with -DBOXWOOD_WITH_EMBREE=ON)\n";
    const nlohmann::ordered_json report = bench::run_bench(cfg);
    if (args.json) {
        std::cout << report.dump(2) << '\n';
    } else {
        bench::print_table(report);
    }
    // A row that disagrees with brute force is a failed benchmark, reported but not timed.
    for (const auto& row : report["results"])
        if (row["status"] != "ok") {
            std::cerr << "boxwood bench: " << row["system"].get<std::string>() << " " << row["accel"].get<std::string>()
                      << " " << row["builder"].get<std::string>() << " " << row["kernel"].get<std::string>()
                      << " disagrees with brute force (see check)\n";
            return 1;
        }
    return 0;
}

const bool bench_registered = register_command(
    {"bench", [](CLI::App& app) { return add_bench_command(app, bench_args); }, [] { return run_bench(bench_args); }});

}  // namespace

}  // namespace boxwood::cli
