// render_overhead: the renderer's overhead against raw raycast throughput on the same rays
// (issue 3: target under 15%). One process, one scene, one accelerator: the primary rays
// through every pixel centre (exactly the rays `render` traces with the uniform sampler at
// 1 spp and a pinhole camera) are traced by Accel::intersect_batch ("raw") and rendered by
// render() with the depth (or normals) integrator ("render"), alternately, median of N runs,
// on 1 thread and on all threads. The render's depths are checked against the raw hits first.
//   render_overhead [SCENE [EYE_X,Y,Z TARGET_X,Y,Z FOV_DEG]] [--width W] [--height H] [--reps N]
//                   [--integrator depth|normals] [--builder NAME] [--threads N]
// With no SCENE: ../shared/scenes/stanford_bunny.obj with its cameras.json camera, 1280x960.
// Overhead = render time / raw time - 1, the median over N alternating (raw, render) pairs, in
// wall time and in process CPU time (steadier when other jobs share the cores).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <time.h>

#include "boxwood/io/import.h"
#include "boxwood/render/renderer.h"

using namespace boxwood;
using namespace boxwood::render;

namespace {

#ifndef BOXWOOD_SCENES_DIR
#define BOXWOOD_SCENES_DIR "../shared/scenes"
#endif

[[noreturn]] void usage(const char* what) {
    std::fprintf(stderr, "render_overhead: %s\n", what);
    std::fprintf(stderr, "usage: render_overhead [SCENE [EYE_X,Y,Z TARGET_X,Y,Z FOV_DEG]] [--width W] [--height H]\n"
                         "                       [--reps N] [--integrator depth|normals] [--builder NAME] [--threads N]\n");
    std::exit(2);
}

Vec3 parse_vec(const char* s) {
    Vec3 v;
    if (std::sscanf(s, "%f,%f,%f", &v.x, &v.y, &v.z) != 3) usage("expected X,Y,Z");
    return v;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// CPU time of the whole process (all threads): on a machine shared with other jobs, waiting
/// for a core is not counted, so the 1-thread comparison is steadier than wall time.
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
    std::string scene_path = std::string(BOXWOOD_SCENES_DIR) + "/stanford_bunny.obj";
    CameraParams cam;  // the bunny's camera in ../shared/scenes/cameras.json
    cam.eye = {-0.0169f, 0.13f, 0.26f};
    cam.target = {-0.0169f, 0.105f, -0.0016f};
    cam.fov_deg = 40.0f;
    int width = 1280, height = 960, reps = 5, max_threads = 0;
    IntegratorKind kind = IntegratorKind::depth;
    BuildOptions build;
    std::vector<const char*> positional;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= argc) usage(("missing value for " + a).c_str());
            return argv[++i];
        };
        if (a == "--width") width = std::atoi(value());
        else if (a == "--height") height = std::atoi(value());
        else if (a == "--reps") reps = std::atoi(value());
        else if (a == "--threads") max_threads = std::atoi(value());
        else if (a == "--builder") build.builder = value();
        else if (a == "--integrator") {
            kind = parse_integrator_kind(value());
            if (kind != IntegratorKind::depth && kind != IntegratorKind::normals) usage("--integrator: depth or normals");
        } else if (a == "-h" || a == "--help") usage("help");
        else if (!a.empty() && a[0] == '-') usage(("unknown option " + a).c_str());
        else positional.push_back(argv[i]);
    }
    if (positional.size() != 0 && positional.size() != 1 && positional.size() != 4) usage("expected SCENE [EYE TARGET FOV]");
    if (width < 1 || height < 1 || reps < 1) usage("width, height and reps must be >= 1");
    if (!positional.empty()) scene_path = positional[0];
    if (positional.size() == 4) {
        cam.eye = parse_vec(positional[1]);
        cam.target = parse_vec(positional[2]);
        cam.fov_deg = float(std::atof(positional[3]));
    } else if (!positional.empty()) {
        const Scene s = load_scene(scene_path);
        if (s.camera) {
            cam.eye = s.camera->eye;
            cam.target = s.camera->target;
            cam.up = s.camera->up;
            cam.fov_deg = s.camera->fov_deg;
        } else {
            usage("a scene without its own camera needs EYE TARGET FOV");
        }
    }

    const Scene scene = load_scene(scene_path);
    const RenderScene rs = RenderScene::build(scene, build, MaterialMapping::mtl, {});
    const ThinLensCamera camera(cam, width, height);
    const int all = max_threads > 0 ? max_threads : int(std::max(1u, std::thread::hardware_concurrency()));

    // The same rays the renderer traces: uniform sampler, 1 spp = the pixel centre.
    const std::size_t n = std::size_t(width) * std::size_t(height);
    std::vector<Ray> rays;
    rays.reserve(n);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) rays.push_back(camera.pinhole_ray(float(x) + 0.5f, float(y) + 0.5f));
    std::vector<Hit> hits(n);

    IntegratorParams ip;
    ip.kind = kind;
    const auto integrator = make_integrator(rs, ip);
    RenderOptions options;
    options.width = width;
    options.height = height;
    options.spp = 1;
    options.sampler = SamplerKind::uniform;

    // Check the answer before timing it: the render's values are exactly the raw hits'.
    {
        rs.accel->intersect_batch(rays, hits, all);
        options.threads = all;
        const Film film = boxwood::render::render(rs, camera, *integrator, options);
        std::size_t bad = 0, hit_count = 0;
        for (std::size_t i = 0; i < n; ++i) {
            Vec3 want{};
            if (hits[i].is_hit()) {
                ++hit_count;
                if (kind == IntegratorKind::depth) {
                    const float d = hits[i].t * length(rays[i].dir);
                    want = {d, d, d};
                } else {
                    want = face_normal(rs.triangles[hits[i].prim]);
                }
            }
            const Vec3 got{film.rgb[3 * i], film.rgb[3 * i + 1], film.rgb[3 * i + 2]};
            if (!(got == want)) ++bad;
        }
        if (bad) {
            std::fprintf(stderr, "render_overhead: %zu of %zu pixels differ from the raw hits\n", bad, n);
            return 1;
        }
        std::printf("scene %s: %zu triangles, %dx%d primary rays (%zu hit), %s %s, %s integrator, median of %d\n",
                    scene_path.c_str(), rs.triangles.size(), width, height, hit_count, build.accel.c_str(),
                    build.builder.c_str(), to_string(kind).c_str(), reps);
    }

    std::printf("%-8s %12s %12s %10s %10s %10s %12s\n", "threads", "raw Mrays/s", "render", "raw ms",
                "render ms", "overhead", "cpu overhead");
    std::vector<int> thread_counts = {1};
    if (all > 1) thread_counts.push_back(all);
    for (int threads : thread_counts) {
        options.threads = threads;
        std::vector<double> raw, ren, ratio, cpu_ratio;
        for (int r = 0; r < reps + 1; ++r) {  // raw and render alternate; the first round warms up
            auto t0 = std::chrono::steady_clock::now();
            double c0 = cpu_seconds();
            rs.accel->intersect_batch(rays, hits, threads);
            const double tr = seconds_since(t0), cr = cpu_seconds() - c0;
            t0 = std::chrono::steady_clock::now();
            c0 = cpu_seconds();
            const Film film = boxwood::render::render(rs, camera, *integrator, options);
            const double tf = seconds_since(t0), cf = cpu_seconds() - c0;
            if (film.rgb.empty()) return 1;
            if (r == 0) continue;
            raw.push_back(tr);
            ren.push_back(tf);
            ratio.push_back(tf / tr);
            cpu_ratio.push_back(cf / cr);
        }
        const double mr = median(raw), mf = median(ren);
        // Overhead = render time / raw time - 1, the median over the alternating pairs.
        std::printf("%-8d %12.3f %12.3f %10.1f %10.1f %9.1f%% %11.1f%%\n", threads, double(n) / mr * 1e-6,
                    double(n) / mf * 1e-6, mr * 1e3, mf * 1e3, (median(ratio) - 1.0) * 100.0,
                    (median(cpu_ratio) - 1.0) * 100.0);
    }
    return 0;
}
