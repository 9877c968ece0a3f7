// build_memory: build time and peak memory of one BVH build, per triangle.
//   build_memory [SCENE] [--synthetic N] [--builder NAME] [--threads T] [--width W] [--reps R]
//                [--sbvh-budget B]
// Peak heap = the most bytes allocated with operator new at once during build_accel, above
// what was allocated before it (the mesh): every allocation the build makes, temporaries
// included, counted by replacing the global operator new/delete in this program. Also prints
// the kernel's peak resident set during the build above the resident set before it (VmHWM,
// reset through /proc/self/clear_refs when the kernel allows), and the structure's own bytes
// (stats.bytes). Not a ctest: a 10M-triangle build takes seconds and gigabytes.
//   build/bin/build_memory --synthetic 10000000 --threads 1
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/io/import.h"
#include "workloads.h"

namespace {

std::atomic<std::int64_t> heap_now{0}, heap_peak{0};

void count_alloc(void* p) {
    const auto n = std::int64_t(malloc_usable_size(p));
    const std::int64_t now = heap_now.fetch_add(n, std::memory_order_relaxed) + n;
    std::int64_t peak = heap_peak.load(std::memory_order_relaxed);
    while (now > peak && !heap_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
    }
}
void count_free(void* p) { heap_now.fetch_sub(std::int64_t(malloc_usable_size(p)), std::memory_order_relaxed); }

void* allocate(std::size_t n, std::size_t align) {
    void* p = align <= alignof(std::max_align_t) ? std::malloc(n ? n : 1)
                                                  : std::aligned_alloc(align, (std::max<std::size_t>(n, 1) + align - 1) / align * align);
    if (!p) throw std::bad_alloc();
    count_alloc(p);
    return p;
}
void release(void* p) {
    if (!p) return;
    count_free(p);
    std::free(p);
}

/// A line of /proc/self/status in kB (VmRSS, VmHWM), or -1.
long status_kb(const char* key) {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key, 0) == 0) return std::atol(line.c_str() + std::strlen(key) + 1);
    return -1;
}

bool reset_peak_rss() {
    std::ofstream out("/proc/self/clear_refs");
    out << "5";
    out.flush();
    return bool(out);
}

}  // namespace

void* operator new(std::size_t n) { return allocate(n, 0); }
void* operator new[](std::size_t n) { return allocate(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return allocate(n, std::size_t(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocate(n, std::size_t(a)); }
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }

int main(int argc, char** argv) {
    using namespace boxwood;
    std::string scene;
    std::uint64_t synthetic = 0;
    int reps = 1;
    BuildOptions options;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "build_memory: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--synthetic") synthetic = std::stoull(value());
        else if (a == "--builder") options.builder = value();
        else if (a == "--threads") options.threads = std::stoi(value());
        else if (a == "--width") options.width = std::stoi(value());
        else if (a == "--reps") reps = std::max(1, std::stoi(value()));
        else if (a == "--sbvh-budget") options.sbvh_budget = std::stof(value());
        else if (!a.empty() && a[0] != '-') scene = a;
        else {
            std::fprintf(stderr, "usage: build_memory [SCENE] [--synthetic N] [--builder NAME] [--threads T] "
                                 "[--width W] [--reps R] [--sbvh-budget B]\n");
            return 2;
        }
    }
    std::vector<Triangle> triangles;
    std::string name = scene;
    if (!scene.empty()) {
        triangles = load_scene(scene).triangles();
    } else {
        if (synthetic == 0) synthetic = 1000000;
        triangles = bench::make_synthetic_triangles(synthetic, 1);
        name = "synthetic-" + std::to_string(synthetic);
    }
    const double n = double(triangles.size());
    std::vector<double> ms;
    std::int64_t peak = 0;
    long rss_peak_kb = -1;
    AccelStats stats;
    for (int r = 0; r < reps; ++r) {
        const std::int64_t before = heap_now.load();
        heap_peak.store(before);
        const long rss_before = status_kb("VmRSS:");
        const bool hwm = reset_peak_rss();
        const auto start = std::chrono::steady_clock::now();
        {
            const auto accel = build_accel(triangles, options);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
            stats = accel->stats();
        }
        peak = std::max(peak, heap_peak.load() - before);
        if (hwm && rss_before >= 0) rss_peak_kb = std::max(rss_peak_kb, status_kb("VmHWM:") - rss_before);
    }
    std::sort(ms.begin(), ms.end());
    const double median_ms = ms[ms.size() / 2];
    std::printf("%s: %zu triangles, builder %s, width %d, threads %d (0 = all)\n", name.c_str(), triangles.size(),
                stats.builder.c_str(), stats.width, options.threads);
    std::printf("build_accel: %.1f ms median of %d (%.2f Mtris/s); stats build_ms %.1f\n", median_ms, reps,
                n / median_ms * 1e-3, stats.build_ms);
    std::printf("peak heap during the build: %.1f MB = %.1f bytes/triangle (mesh: %.0f bytes/triangle)\n",
                double(peak) / 1e6, double(peak) / n, double(sizeof(Triangle)));
    if (rss_peak_kb >= 0)
        std::printf("peak RSS above the RSS before the build: %.1f MB = %.1f bytes/triangle\n",
                    double(rss_peak_kb) * 1024.0 / 1e6, double(rss_peak_kb) * 1024.0 / n);
    std::printf("structure: %.1f MB = %.1f bytes/triangle, SAH cost %.2f\n", double(stats.bytes) / 1e6,
                double(stats.bytes) / n, stats.sah_cost);
    return 0;
}
