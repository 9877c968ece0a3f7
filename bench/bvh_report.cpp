// bvh_report: measures every BVH builder x traversal order x kernel on one scene, single
// thread: build ms and SAH cost per builder; Mrays/s on primary rays (one per pixel centre)
// and diffuse rays (one cosine-weighted bounce from each primary hit about the geometric
// normal facing the ray). Hits are checked against brute force on a sample before timing.
//   bvh_report SCENE EYE_X,Y,Z TARGET_X,Y,Z FOV_DEG [WIDTH HEIGHT] [--reps N] [--fast]
//              [--triangle-test watertight|moller-trumbore] [--leaf-size N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/accel/brute_force.h"
#include "boxwood/io/import.h"
#include "workloads.h"

using namespace boxwood;

namespace {

Vec3 parse_vec(const char* s) {
    Vec3 v;
    if (std::sscanf(s, "%f,%f,%f", &v.x, &v.y, &v.z) != 3) {
        std::fprintf(stderr, "bvh_report: expected X,Y,Z, got '%s'\n", s);
        std::exit(2);
    }
    return v;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// Median Mrays/s of `reps` single-threaded passes (after one warm-up pass).
double time_rays(const Accel& accel, const std::vector<Ray>& rays, int reps) {
    std::vector<double> rates;
    volatile std::uint32_t sink = 0;
    for (int r = 0; r <= reps; ++r) {
        auto start = std::chrono::steady_clock::now();
        std::uint32_t acc = 0;
        for (const Ray& ray : rays) acc += accel.intersect(ray).prim;
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        sink = sink + acc;
        if (r > 0) rates.push_back(double(rays.size()) / s * 1e-6);
    }
    return median(rates);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr,
                     "usage: bvh_report SCENE EYE_X,Y,Z TARGET_X,Y,Z FOV_DEG [WIDTH HEIGHT] [--reps N] [--fast]\n"
                     "                  [--triangle-test watertight|moller-trumbore] [--leaf-size N]\n");
        return 2;
    }
    int w = 1024, h = 1024, reps = 5;
    bool fast_only = false;  // --fast: only the iterative kernel with distance order
    TriangleTest test = TriangleTest::watertight;
    int leaf_size = 4;
    std::vector<std::string> rest(argv + 5, argv + argc);
    // Whole-string positive integers only: a typo must not run with a silently wrong value.
    auto positive = [](const std::string& text, const char* what) {
        std::size_t used = 0;
        int value = 0;
        try {
            value = std::stoi(text, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != text.size() || value < 1) {
            std::fprintf(stderr, "bvh_report: %s: expected a positive integer, got '%s'\n", what, text.c_str());
            std::exit(2);
        }
        return value;
    };
    for (std::size_t i = 0; i < rest.size(); ++i) {
        if (rest[i] == "--reps" && i + 1 < rest.size()) reps = positive(rest[++i], "--reps");
        else if (rest[i] == "--fast") fast_only = true;
        else if (rest[i] == "--triangle-test" && i + 1 < rest.size()) {
            try {
                test = parse_triangle_test(rest[++i]);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "bvh_report: --triangle-test: %s\n", e.what());
                return 2;
            }
        }
        else if (rest[i] == "--leaf-size" && i + 1 < rest.size()) leaf_size = positive(rest[++i], "--leaf-size");
        else if (i + 1 < rest.size() && rest[i][0] != '-') {
            w = positive(rest[i], "WIDTH");
            h = positive(rest[++i], "HEIGHT");
        } else {
            std::fprintf(stderr, "bvh_report: unknown or incomplete argument '%s'\n", rest[i].c_str());
            return 2;
        }
    }
    try {
        const Scene scene = load_scene(argv[1]);
        const std::vector<Triangle> tris = scene.triangles();
        Camera camera;
        camera.eye = parse_vec(argv[2]);
        camera.target = parse_vec(argv[3]);
        camera.fov_deg = std::stof(argv[4]);
        // The same workloads as `boxwood bench` (bench/harness/workloads.h).
        const auto primary = bench::make_primary_rays(camera, w, h);
        BuildOptions base;
        base.threads = 1;
        base.triangle_test = test;
        base.leaf_size = leaf_size;
        auto reference = build_accel(tris, base);
        std::vector<Hit> hits(primary.size());
        reference->intersect_batch(primary, hits);
        const float tmin = 1e-4f * length(scene.bounds().extent());
        const auto diffuse = bench::make_diffuse_rays(tris, primary, hits, tmin, /*seed=*/1);
        std::printf("scene %s: %zu triangles, %zu primary rays, %zu diffuse rays, 1 thread, median of %d\n",
                    argv[1], tris.size(), primary.size(), diffuse.size(), reps);

        // Brute-force check on a sample of both workloads before anything is timed.
        BruteForce brute(tris, TriangleTest::watertight);
        std::vector<Ray> sample;
        for (std::size_t i = 0; i < primary.size(); i += primary.size() / 97 + 1) sample.push_back(primary[i]);
        for (std::size_t i = 0; i < diffuse.size(); i += diffuse.size() / 97 + 1) sample.push_back(diffuse[i]);
        std::vector<Hit> truth;
        for (const Ray& r : sample) truth.push_back(brute.intersect(r));

        std::printf("%-17s %-16s %-10s %9s %9s %9s %10s %10s %7s %12s %12s\n", "builder", "order", "kernel",
                    "build_ms", "sah_cost", "nodes", "primary", "diffuse", "check", "prim n/tri", "diff n/tri");
        for (const std::string& builder : bvh_builder_names())
            for (TraversalOrder order : {TraversalOrder::distance, TraversalOrder::split_axis_sign,
                                         TraversalOrder::centroid_axis})
                for (TraversalKernel kernel : {TraversalKernel::iterative, TraversalKernel::recursive}) {
                    if (fast_only && (order != TraversalOrder::distance || kernel != TraversalKernel::iterative))
                        continue;
                    BuildOptions o = base;
                    o.builder = builder;
                    o.order = order;
                    o.kernel = kernel;
                    std::vector<double> build_ms;
                    std::unique_ptr<Accel> accel;
                    for (int r = 0; r < (order == TraversalOrder::distance && kernel == TraversalKernel::iterative ? reps : 1); ++r) {
                        accel = build_accel(tris, o);
                        build_ms.push_back(accel->stats().build_ms);
                    }
                    std::size_t wrong = 0;
                    for (std::size_t i = 0; i < sample.size(); ++i) {
                        const Hit got = accel->intersect(sample[i]);
                        wrong += got.prim != truth[i].prim &&
                                 !(got.is_hit() && truth[i].is_hit() && std::fabs(got.t - truth[i].t) <= 1e-5f * truth[i].t);
                    }
                    const AccelStats s = accel->stats();
                    // Work per ray from a counting pass outside the timed runs.
                    TraversalCounters primary_work, diffuse_work;
                    for (const Ray& ray : primary) accel->intersect_counted(ray, primary_work);
                    for (const Ray& ray : diffuse) accel->intersect_counted(ray, diffuse_work);
                    const double p = time_rays(*accel, primary, reps), d = time_rays(*accel, diffuse, reps);
                    std::printf("%-17s %-16s %-10s %9.1f %9.2f %9llu %10.2f %10.2f %7s %6.1f/%-5.1f %6.1f/%-5.1f\n",
                                builder.c_str(), to_string(order).c_str(), to_string(kernel).c_str(), median(build_ms),
                                s.sah_cost, (unsigned long long)s.nodes, p, d, wrong == 0 ? "ok" : "WRONG",
                                double(primary_work.nodes_visited) / primary.size(),
                                double(primary_work.triangles_tested) / primary.size(),
                                double(diffuse_work.nodes_visited) / diffuse.size(),
                                double(diffuse_work.triangles_tested) / diffuse.size());
                    std::fflush(stdout);
                }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bvh_report: %s\n", e.what());
        return 1;
    }
    return 0;
}
