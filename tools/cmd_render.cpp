// `boxwood render [SCENE] [-o OUT.png|OUT.exr] [camera, sampler, integrator, accelerator options]`
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "boxwood/core/error.h"
#include "boxwood/geometry/default_scene.h"
#include "boxwood/io/camera_list.h"
#include "boxwood/io/image.h"
#include "boxwood/io/import.h"
#include "boxwood/render/camera/camera.h"
#include "boxwood/render/film/film.h"
#include "boxwood/render/integrator/integrator.h"
#include "boxwood/render/renderer.h"
#include "commands.h"
#include "render_setup.h"

namespace boxwood::cli {

namespace {

using namespace boxwood::render;

/// Options of `boxwood render` as typed (vectors stay strings so errors can quote them).
struct RenderArgs {
    std::string scene;
    std::string output = "boxwood.png";
    int width = 640, height = 480, spp = 16;
    std::string sampler = "sobol", rng = "counter", integrator = "path";
    std::uint64_t seed = 0;
    int max_depth = 8;
    std::string eye, target, up, focus_at, camera_file, env;
    std::optional<float> fov, aperture, focus_distance, ao_distance;
    std::string focus_surface = "plane", tone_map = "aces";
    float exposure = 0.0f;
    bool variance = false, quiet = false, no_packets = false;
    double target_error = 0.0;
    int max_spp = 1024;
    std::string spp_map;
    AccelArgs accel;
    ImportLimits limits;
};

RenderArgs render_args;

std::atomic<bool> interrupted{false};
extern "C" void on_sigint(int) {
    interrupted.store(true);
    std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

std::vector<float> parse_floats(const std::string& option, const std::string& text, std::size_t count) {
    std::vector<float> out;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, ',')) {
        std::size_t used = 0;
        float v = 0;
        try {
            v = std::stof(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != part.size() || !std::isfinite(v))
            throw InvalidArgument(option + " " + text + ": '" + part + "' is not a finite number");
        out.push_back(v);
    }
    if (out.size() != count)
        throw InvalidArgument(option + " " + text + ": expected " + std::to_string(count) + " comma-separated numbers");
    return out;
}

Vec3 parse_vec3(const std::string& option, const std::string& text) {
    const auto v = parse_floats(option, text, 3);
    return {v[0], v[1], v[2]};
}

std::string show(Vec3 v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%g,%g,%g", v.x, v.y, v.z);
    return buf;
}

template <typename F>
auto with_option(const std::string& option, const std::string& value, F&& f) {
    try {
        return f();
    } catch (const InvalidArgument& e) {
        const std::string msg = e.what();
        if (msg.rfind("--", 0) == 0) throw;
        throw InvalidArgument(option + " " + value + ": " + msg);
    }
}

/// The extension of an --spp-map path, lower case (like -o, case does not matter).
std::string spp_map_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void check_output(const std::string& out) {
    if (!is_supported_image_path(out))
        throw InvalidArgument("-o " + out + ": unknown image format (expected .png or .exr)");
    const std::filesystem::path folder = std::filesystem::path(out).parent_path();
    std::error_code ec;
    if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
        throw IoError(out + ": cannot write image: folder " + folder.string() + " does not exist");
}

}  // namespace

Camera choose_camera(const Scene& scene, const std::string& scene_path, const std::string& camera_file, float fov_deg,
                     float aspect, std::string* source) {
    const bool builtin = scene_path.empty();
    std::string camera_source;
    std::optional<ListedCamera> from_json;
    if (!camera_file.empty()) {
        from_json = find_listed_camera(scene_path, camera_file);
        if (!from_json) throw IoError(camera_file + ": no camera for " + scene_path);
    } else if (!builtin && !scene.camera) {
        from_json = find_listed_camera(scene_path);
    }
    Camera camera;
    if (from_json) {
        camera = from_json->camera;
        camera_source = from_json->list;
    } else if (scene.camera) {
        camera = *scene.camera;
        camera_source = builtin ? "built-in scene" : "the scene file";
    } else {
        camera = frame_bounds(scene.bounds(), fov_deg, aspect);
        camera_source = "framing of the scene bounds";
    }
    if (source) *source = camera_source;
    return camera;
}

namespace {

std::string format_seconds(double s) {
    char buf[32];
    if (s < 60) std::snprintf(buf, sizeof buf, "%.1f s", s);
    else std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
    return buf;
}

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderArgs& a) {
    CLI::App* cmd = app.add_subcommand(
        "render",
        "Render a scene to PNG (sRGB, tone-mapped) or EXR (linear float32). With no SCENE, renders the "
        "built-in scene (a room with an area light, a Menger sponge and glass, gold and mirror spheres, "
        "~146k triangles) with depth of field.");
    cmd->add_option("SCENE", a.scene, "Scene file: .obj, .ply, .gltf or .glb (default: the built-in scene)");
    cmd->add_option("-o,--output", a.output, "Output image: .png or .exr (written atomically)")->capture_default_str();
    const std::string image = "Image and sampling";
    cmd->add_option("--width", a.width, "Image width in pixels")->capture_default_str()->group(image);
    cmd->add_option("--height", a.height, "Image height in pixels")->capture_default_str()->group(image);
    cmd->add_option("--spp", a.spp,
                    "Samples per pixel (>= 1). uniform and stratified round up to the next square (10 -> 16, "
                    "a sqrt x sqrt grid); sobol rounds up to the next power of two (10 -> 16, a full (0,m,2)-net); "
                    "random, halton, hammersley and r2 use the count as given (hammersley is a (0,m,2)-net when "
                    "it is a power of two). The count used is logged.")
        ->capture_default_str()->group(image);
    cmd->add_option("--sampler", a.sampler, "random, uniform, stratified, halton, hammersley, sobol (Owen-scrambled), r2")
        ->capture_default_str()->group(image);
    cmd->add_option("--rng", a.rng, "Engine of the random sampler: counter (hash of seed, pixel, sample, dimension), "
                                    "pcg (PCG32 stream per pixel), mt19937 (seeded per pixel)")
        ->capture_default_str()->group(image);
    cmd->add_option("--seed", a.seed, "Seed: the same seed gives a bit-identical image at any thread count")
        ->capture_default_str()->group(image);
    cmd->add_option("--tonemap", a.tone_map, "PNG tone map for path: clamp, reinhard, aces")->capture_default_str()->group(image);
    cmd->add_option("--exposure", a.exposure, "PNG exposure in stops for path")->capture_default_str()->group(image);
    cmd->add_option("--target-error", a.target_error,
                    "Adaptive sampling: each pixel takes --spp samples (at least 2), then doubles its count until the "
                    "standard error of its mean luminance (sqrt(sample variance / n)) is <= E or it reaches --max-spp. "
                    "Needs a progressive sampler: random, halton, sobol or r2 (0 = off)")
        ->capture_default_str()->group(image);
    cmd->add_option("--max-spp", a.max_spp, "Adaptive sampling: the most samples a pixel takes (sobol: next power of two)")
        ->capture_default_str()->group(image);
    cmd->add_option("--spp-map", a.spp_map,
                    "Adaptive sampling: write the samples taken per pixel to OUT.exr or OUT.pfm (counts) or OUT.png "
                    "(grey, count / max-spp)")->group(image);
    cmd->add_flag("--variance", a.variance, "EXR: add a 'variance' channel (variance of each pixel's mean luminance)")->group(image);

    const std::string integ = "Integrator";
    cmd->add_option("--integrator", a.integrator, "path, ao, normals, depth, heatmap")->capture_default_str()->group(integ);
    cmd->add_option("--max-depth", a.max_depth, "path: path segments (1 = emitters seen directly, 2 = + direct light, ...)")
        ->capture_default_str()->group(integ);
    cmd->add_option("--ao-distance", a.ao_distance, "ao: ray length (default: 10% of the scene's bounding diagonal)")->group(integ);
    cmd->add_option("--env", a.env, "path: constant environment radiance R,G,B (default 1,1,1 when the scene has no "
                                    "emissive triangles, else 0,0,0)")->group(integ);

    const std::string cam = "Camera";
    cmd->add_option("--eye", a.eye, "Camera position X,Y,Z")->group(cam);
    cmd->add_option("--target", a.target, "Point looked at X,Y,Z")->group(cam);
    cmd->add_option("--up", a.up, "Up direction X,Y,Z")->group(cam);
    cmd->add_option("--fov", a.fov, "Vertical field of view in degrees, in (0, 180)")->group(cam);
    cmd->add_option("--camera-file", a.camera_file,
                    "cameras.json to take the camera from (default: one next to the scene or in its parent folder, "
                    "used when an entry's 'file' is the scene)")->group(cam);
    cmd->add_option("--aperture", a.aperture, "Thin-lens radius in world units (0 = pinhole)")->group(cam);
    auto* fd = cmd->add_option("--focus-distance", a.focus_distance,
                               "Focus distance (default |target - eye|)")->group(cam);
    auto* fa = cmd->add_option("--focus-at", a.focus_at, "Focus on the first hit through pixel X,Y")->group(cam);
    fd->excludes(fa);
    cmd->add_option("--focus-surface", a.focus_surface,
                    "plane (focus plane at the distance along the optical axis) or sphere (focus at the distance "
                    "along every primary ray)")->capture_default_str()->group(cam);
    cmd->add_flag("--no-packets", a.no_packets,
                  "Trace camera rays one at a time instead of in 4x4-pixel packets (the packets are used with a "
                  "pinhole camera, a stateless sampler, any integrator but heatmap, no --target-error; the image "
                  "is bit-identical either way)");
    cmd->add_flag("-q,--quiet", a.quiet, "No progress bar or log lines on stderr (errors are still reported)");
    add_accel_options(*cmd, a.accel);
    add_limit_options(*cmd, a.limits);
    return cmd;
}

int run_render(const RenderArgs& a) {
    // 1. Validate everything that needs no scene, so bad usage fails before any work.
    const BuildOptions build = to_build_options(a.accel);
    RenderOptions ro;
    ro.width = a.width;
    ro.height = a.height;
    ro.spp = a.spp;
    ro.sampler = with_option("--sampler", a.sampler, [&] { return parse_sampler_kind(a.sampler); });
    ro.rng = with_option("--rng", a.rng, [&] { return parse_rng_kind(a.rng); });
    ro.seed = a.seed;
    ro.threads = a.accel.threads;
    ro.variance = a.variance;
    ro.target_error = a.target_error;
    ro.max_spp = a.max_spp;
    ro.packets = !a.no_packets;
    ro.max_memory = a.limits.max_memory;
    ro.validate();
    if (!a.spp_map.empty()) {
        if (ro.target_error <= 0.0) throw InvalidArgument("--spp-map " + a.spp_map + ": needs --target-error");
        const std::string ext = spp_map_extension(a.spp_map);
        if (ext != ".exr" && ext != ".png" && ext != ".pfm")
            throw InvalidArgument("--spp-map " + a.spp_map + ": unknown image format (expected .exr, .pfm or .png)");
        // Checked now, not after a long render.
        const std::filesystem::path folder = std::filesystem::path(a.spp_map).parent_path();
        std::error_code ec;
        if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
            throw IoError(a.spp_map + ": cannot write the spp map: folder " + folder.string() + " does not exist");
    }
    IntegratorParams ip;
    ip.kind = with_option("--integrator", a.integrator, [&] { return parse_integrator_kind(a.integrator); });
    if (a.max_depth < 1) throw InvalidArgument("--max-depth " + std::to_string(a.max_depth) + ": must be >= 1");
    ip.max_depth = a.max_depth;
    if (a.ao_distance && !(*a.ao_distance > 0.0f && std::isfinite(*a.ao_distance)))
        throw InvalidArgument("--ao-distance " + std::to_string(*a.ao_distance) + ": must be finite and > 0");
    ip.ao_distance = a.ao_distance.value_or(0.0f);
    const FocusSurface focus_surface = parse_focus_surface(a.focus_surface);
    DisplayOptions display;
    display.tone_map = parse_tone_map(a.tone_map);
    display.exposure_ev = a.exposure;
    std::optional<Vec3> env;
    if (!a.env.empty()) {
        env = parse_vec3("--env", a.env);
        if (env->x < 0 || env->y < 0 || env->z < 0) throw InvalidArgument("--env " + a.env + ": radiance must be >= 0");
    }
    std::optional<Vec3> eye, target, up;
    if (!a.eye.empty()) eye = parse_vec3("--eye", a.eye);
    if (!a.target.empty()) target = parse_vec3("--target", a.target);
    if (!a.up.empty()) up = parse_vec3("--up", a.up);
    std::optional<std::array<float, 2>> focus_at;
    if (!a.focus_at.empty()) {
        const auto v = parse_floats("--focus-at", a.focus_at, 2);
        if (v[0] < 0 || v[1] < 0 || v[0] >= float(a.width) || v[1] >= float(a.height))
            throw InvalidArgument("--focus-at " + a.focus_at + ": pixel outside the " + std::to_string(a.width) + "x" +
                                  std::to_string(a.height) + " image");
        focus_at = {v[0], v[1]};
    }
    if (a.aperture && !(*a.aperture >= 0.0f && std::isfinite(*a.aperture))) {
        std::ostringstream s;
        s << *a.aperture;
        throw InvalidArgument("--aperture " + s.str() + ": must be a finite lens radius >= 0");
    }
    if (a.focus_distance && !(*a.focus_distance > 0.0f && std::isfinite(*a.focus_distance))) {
        std::ostringstream s;
        s << *a.focus_distance;
        throw InvalidArgument("--focus-distance " + s.str() + ": must be finite and > 0");
    }
    if (a.fov && !(*a.fov > 0.0f && *a.fov < 180.0f)) {
        std::ostringstream s;
        s << *a.fov;
        throw InvalidArgument("--fov " + s.str() + ": must lie in (0, 180) degrees");
    }
    check_output(a.output);

    // 2. The scene and its camera.
    auto start = std::chrono::steady_clock::now();
    const bool builtin = a.scene.empty();
    const Scene scene = builtin ? make_default_render_scene() : load_scene(a.scene, a.limits);
    const std::string scene_name = builtin ? "built-in" : a.scene;
    std::string camera_source;
    const float aspect = float(a.width) / float(a.height);
    Camera camera = choose_camera(scene, a.scene, a.camera_file, a.fov.value_or(40.0f), aspect, &camera_source);
    const bool moved = eye || target;
    if (eye) camera.eye = *eye;
    if (target) camera.target = *target;
    if (up) camera.up = *up;
    if (a.fov) camera.fov_deg = *a.fov;

    CameraParams cp;
    cp.eye = camera.eye;
    cp.target = camera.target;
    cp.up = camera.up;
    cp.fov_deg = camera.fov_deg;
    cp.focus_surface = focus_surface;
    if (builtin) {
        const DefaultSceneLens lens = default_render_scene_lens();
        cp.aperture = lens.aperture;
        if (!moved) cp.focus_distance = lens.focus_distance;
    }
    if (a.aperture) cp.aperture = *a.aperture;
    if (a.focus_distance) cp.focus_distance = *a.focus_distance;
    cp.validate();  // up parallel to the view, eye == target, ...

    // 3. Build.
    log_line(a.quiet, "loaded " + scene_name + ": " + std::to_string(scene.triangle_count()) + " triangles (" +
                          format_seconds(ms_since(start) / 1e3) + ")");
    const Vec3 environment = env ? *env : default_environment(scene);
    const MaterialMapping mapping = material_mapping_for(a.scene);
    start = std::chrono::steady_clock::now();
    const RenderScene rs = RenderScene::build(scene, build, mapping, environment);
    log_line(a.quiet, "built " + build.accel + (build.accel == "bvh" ? " (" + build.builder + ")" : "") + " in " +
                          format_seconds(ms_since(start) / 1e3) + "; " + std::to_string(rs.emitters.size()) +
                          " emissive triangles");

    if (focus_at) {
        const ThinLensCamera pinhole(cp, a.width, a.height);
        const Ray ray = pinhole.pinhole_ray((*focus_at)[0] + 0.5f, (*focus_at)[1] + 0.5f);
        const Hit hit = rs.accel->intersect(ray);
        if (!hit.is_hit()) throw InvalidArgument("--focus-at " + a.focus_at + ": the ray through this pixel hits nothing");
        // Put the hit on the focal surface: along the axis for a plane, along the ray for a sphere.
        cp.focus_distance = focus_surface == FocusSurface::plane ? hit.t * dot(ray.dir, pinhole.forward()) : hit.t;
    }
    const ThinLensCamera lens_camera(cp, a.width, a.height);
    log_line(a.quiet, "camera from " + camera_source + ": eye " + show(cp.eye) + ", target " + show(cp.target) +
                          ", fov " + std::to_string(cp.fov_deg) + ", aperture " + std::to_string(cp.aperture) +
                          ", focus " + std::to_string(lens_camera.focus_distance()) + " (" + to_string(focus_surface) + ")");
    const int used_spp = effective_spp(ro.sampler, ro.spp);
    if (used_spp != ro.spp)
        log_line(a.quiet, "--spp " + std::to_string(ro.spp) + " rounded up to " + std::to_string(used_spp) + " for " + a.sampler);
    const std::unique_ptr<Integrator> integrator = make_integrator(rs, ip);

    // 4. Render, with a progress bar on a terminal and Ctrl-C stopping early.
    std::atomic<int> tiles_done{0};
    std::atomic<bool> finished{false};
    const int tiles = tile_count(ro);
    const bool show_progress = !a.quiet && isatty(STDERR_FILENO);
    interrupted = false;
    const auto previous = std::signal(SIGINT, on_sigint);
    const auto render_start = std::chrono::steady_clock::now();
    std::thread progress;
    if (show_progress) {
        progress = std::thread([&] {
            while (!finished.load()) {
                const int done = tiles_done.load();
                const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - render_start).count();
                const double fraction = double(done) / tiles;
                const int width = 30, filled = int(fraction * width);
                std::string bar(std::size_t(filled), '#');
                bar.resize(width, '.');
                const std::string eta = done > 0 ? format_seconds(elapsed / fraction - elapsed) : "?";
                std::fprintf(stderr, "\r[%s] %3d%%  %s elapsed, ETA %s   ", bar.c_str(), int(fraction * 100),
                             format_seconds(elapsed).c_str(), eta.c_str());
                std::fflush(stderr);
                for (int i = 0; i < 10 && !finished.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
            }
            std::fprintf(stderr, "\r%70s\r", "");
        });
    }
    RenderStats stats;
    RenderControl control;
    control.cancel = &interrupted;
    control.tiles_done = &tiles_done;
    Film film;
    try {
        film = boxwood::render::render(rs, lens_camera, *integrator, ro, &stats, control);
    } catch (...) {
        finished = true;
        if (progress.joinable()) progress.join();
        std::signal(SIGINT, previous);
        throw;
    }
    finished = true;
    if (progress.joinable()) progress.join();
    std::signal(SIGINT, previous == SIG_ERR ? SIG_DFL : previous);

    char buf[256];
    std::snprintf(buf, sizeof buf, "rendered %dx%d, %s%d spp (%s), %s: %s, %.1f M rays, %.2f Mrays/s", a.width, a.height,
                  ro.target_error > 0.0 ? "up to " : "", stats.spp, a.sampler.c_str(), a.integrator.c_str(), format_seconds(stats.seconds).c_str(),
                  double(stats.rays) / 1e6, stats.seconds > 0 ? double(stats.rays) / stats.seconds / 1e6 : 0.0);
    log_line(a.quiet, buf);
    if (ro.target_error > 0.0) {
        std::snprintf(buf, sizeof buf, "adaptive: target error %g, mean %.1f spp per pixel (max %d)", ro.target_error,
                      stats.mean_spp, stats.spp);
        log_line(a.quiet, buf);
    }

    // 5. Write.
    switch (ip.kind) {
    case IntegratorKind::path: display.mode = DisplayMode::radiance; break;
    case IntegratorKind::ao: display.mode = DisplayMode::fraction; break;
    case IntegratorKind::normals: display.mode = DisplayMode::normals; break;
    case IntegratorKind::depth: display.mode = DisplayMode::depth; break;
    case IntegratorKind::heatmap: display.mode = DisplayMode::heatmap; break;
    }
    if (ip.kind == IntegratorKind::heatmap || ip.kind == IntegratorKind::depth) {
        const DisplayRange range = display_range(film, display.mode);
        std::snprintf(buf, sizeof buf, ip.kind == IntegratorKind::heatmap
                                           ? "heatmap scale: %.0f .. %.0f nodes visited + triangles tested per camera ray (blue .. red; misses black)"
                                           : "depth scale: %g .. %g (black .. white; misses black)",
                      double(range.lo), double(range.hi));
        log_line(a.quiet, buf);
    }
    write_film(film, a.output, display);
    if (!a.spp_map.empty()) {
        const std::string ext = spp_map_extension(a.spp_map);
        if (ext == ".exr") {
            write_exr(a.spp_map, a.width, a.height, {ImageChannel{"spp", film.spp_map}});
        } else if (ext == ".pfm") {
            write_pfm(a.spp_map, a.width, a.height, film.spp_map);
        } else {
            std::vector<std::uint8_t> grey(film.spp_map.size() * 3);
            for (std::size_t i = 0; i < film.spp_map.size(); ++i)
                grey[3 * i] = grey[3 * i + 1] = grey[3 * i + 2] =
                    std::uint8_t(std::lround(255.0 * std::min(1.0, double(film.spp_map[i]) / stats.spp)));
            write_png(a.spp_map, a.width, a.height, grey);
        }
        log_line(a.quiet, "wrote spp map " + a.spp_map);
    }
    if (!stats.complete) {
        std::fprintf(stderr, "boxwood render: interrupted: wrote a PARTIAL image (%d of %d tiles) to %s\n",
                     stats.tiles_done, stats.tiles_total, a.output.c_str());
        return 130;
    }
    log_line(a.quiet, "wrote " + a.output);
    return 0;
}

namespace {
const bool render_registered = register_command(
    {"render", [](CLI::App& app) { return add_render_command(app, render_args); },
     [] { return run_render(render_args); }});
}  // namespace

}  // namespace boxwood::cli
