// `boxwood raycast SCENE --rays IN.rays --out OUT.hits|OUT.occ [--any-hit] [accelerator options]`
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <string>
#include <vector>

#include <unistd.h>

#include "boxwood/accel/accel.h"
#include "boxwood/core/error.h"
#include "boxwood/io/import.h"
#include "boxwood/io/ray_file.h"
#include "commands.h"

namespace boxwood::cli {

namespace {

bool ends_with(const std::string& text, const std::string& suffix) {
    return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string format_rate(double rays, double ms) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f Mrays/s", ms > 0.0 ? rays / (ms * 1e3) : 0.0);
    return buf;
}

std::string format_ms(double ms) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f ms", ms);
    return buf;
}

/// Fails before any work if the output cannot be created: its folder must exist and be writable.
void check_output_folder(const std::string& out) {
    std::error_code ec;
    if (out.empty()) throw InvalidArgument("--out: empty output path");
    if (std::filesystem::is_directory(out, ec))
        throw IoError(out + ": cannot write: it is a directory (give a file name ending in .hits or .occ)");
    const std::filesystem::path folder = std::filesystem::path(out).parent_path();
    const std::filesystem::path shown = folder.empty() ? "." : folder;
    if (!std::filesystem::is_directory(shown, ec))
        throw IoError(out + ": cannot write: folder '" + shown.string() + "' does not exist");
    if (::access(shown.c_str(), W_OK) != 0)
        throw IoError(out + ": cannot write: folder '" + shown.string() + "' is not writable");
}

}  // namespace

CLI::App* add_raycast_command(CLI::App& app, RaycastArgs& args) {
    CLI::App* cmd = app.add_subcommand(
        "raycast",
        "Trace a binary ray file against a scene and write the closest hits (.hits) or, with "
        "--any-hit, occlusion bytes (.occ). Runs on all cores unless --threads is given.");
    cmd->add_option("SCENE", args.scene, "Scene file: .obj, .ply, .gltf or .glb")->required();
    cmd->add_option("--rays", args.rays,
                    "Input rays: little-endian float32 ox oy oz tmin dx dy dz tmax, 32 bytes per ray")
        ->required();
    cmd->add_option("--out", args.out,
                    "Output file, written atomically: .hits (16 bytes per ray: float t, uint32 prim, "
                    "float u, float v) or, with --any-hit, .occ (1 byte per ray)")
        ->required();
    cmd->add_flag("--any-hit", args.any_hit, "Occlusion queries (stop at the first hit); --out must end in .occ");
    cmd->add_flag("--no-packets", args.no_packets,
                  "Trace every ray alone. By default each run of 16 consecutive rays that share their origin and "
                  "direction signs (camera rays, rays from one point) is traced as one packet; the output is "
                  "identical either way");
    cmd->add_flag("-q,--quiet", args.quiet, "No log lines on stderr (errors are still reported)");
    add_accel_options(*cmd, args.accel);
    add_limit_options(*cmd, args.limits);
    return cmd;
}

int run_raycast(const RaycastArgs& args) {
    const BuildOptions options = to_build_options(args.accel);
    // The output kind follows the query kind; a mismatch is almost surely a typo.
    if (args.any_hit && !ends_with(args.out, ".occ"))
        throw InvalidArgument("--out: '" + args.out + "' must end in .occ with --any-hit");
    if (!args.any_hit && ends_with(args.out, ".occ"))
        throw InvalidArgument("--out: '" + args.out +
                              "' ends in .occ, which needs --any-hit (closest hits go to .hits)");

    check_output_folder(args.out);

    // Read both inputs before logging anything, so a bad file gives exactly one line on stderr.
    auto start = std::chrono::steady_clock::now();
    const Scene scene = load_scene(args.scene, args.limits);
    const std::vector<Triangle> triangles = scene.triangles();
    const double load_ms = ms_since(start);
    // The rays, their answers and the scene's build must fit before the file is read.
    check_rays_file_fits(args.rays, double(sizeof(Ray) + sizeof(Hit)),
                         double(triangles.size()) * double(ImportLimits::bytes_per_triangle),
                         "with their hits and the scene", args.limits);
    start = std::chrono::steady_clock::now();
    const std::vector<Ray> rays = read_rays(args.rays);
    const double read_ms = ms_since(start);
    log_line(args.quiet, "loaded " + args.scene + ": " + std::to_string(triangles.size()) + " triangles in " +
                             format_ms(load_ms));
    log_line(args.quiet,
             "read " + args.rays + ": " + std::to_string(rays.size()) + " rays in " + format_ms(read_ms));

    start = std::chrono::steady_clock::now();
    const std::unique_ptr<Accel> accel = build_accel(triangles, options);
    const AccelStats stats = accel->stats();
    log_line(args.quiet, "built " + stats.accel + (stats.builder.empty() ? "" : " (" + stats.builder + ")") +
                             " in " + format_ms(ms_since(start)));

    if (args.any_hit) {
        std::vector<std::uint8_t> occluded(rays.size(), 0);
        start = std::chrono::steady_clock::now();
        const std::size_t packed = accel->occluded_batch(rays, occluded, options.threads, !args.no_packets);
        const double trace_ms = ms_since(start);
        std::size_t count = 0;
        for (const std::uint8_t o : occluded) count += o;
        log_line(args.quiet, "traced " + std::to_string(rays.size()) + " occlusion rays in " +
                                 format_ms(trace_ms) + " (" + format_rate(double(rays.size()), trace_ms) +
                                 "), " + std::to_string(count) + " occluded, " + std::to_string(packed) +
                                 " in packets");
        write_occlusion(args.out, occluded);
    } else {
        std::vector<Hit> hits(rays.size());
        start = std::chrono::steady_clock::now();
        const std::size_t packed = accel->intersect_batch(rays, hits, options.threads, !args.no_packets);
        const double trace_ms = ms_since(start);
        std::size_t count = 0;
        for (const Hit& h : hits) count += h.is_hit() ? 1 : 0;
        log_line(args.quiet, "traced " + std::to_string(rays.size()) + " rays in " + format_ms(trace_ms) +
                                 " (" + format_rate(double(rays.size()), trace_ms) + "), " +
                                 std::to_string(count) + " hit, " + std::to_string(packed) + " in packets");
        write_hits(args.out, hits);
    }
    log_line(args.quiet, "wrote " + args.out);
    return 0;
}

namespace {
RaycastArgs raycast_args;
const bool raycast_registered = register_command(
    {"raycast", [](CLI::App& app) { return add_raycast_command(app, raycast_args); },
     [] { return run_raycast(raycast_args); }});
}  // namespace

}  // namespace boxwood::cli
