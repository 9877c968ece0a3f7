#include "boxwood/accel/accel.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/bih/bih.h"
#include "boxwood/accel/bvh/bvh.h"
#include "boxwood/accel/kdtree/kdtree.h"
#include "boxwood/accel/grid/grid.h"
#include "boxwood/accel/octree/octree.h"
#include "boxwood/accel/bvh/wide_bvh.h"
#include "boxwood/core/check.h"
#include "boxwood/core/error.h"
#include "boxwood/core/strings.h"

namespace boxwood {

namespace {

/// Runs body over [0, n) in chunks on `threads` threads (0 = all cores).
template <typename Body>
void parallel_chunks(std::size_t n, int threads, Body&& body) {
    auto run = [&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64),  // 64 runs of 16 rays
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
                          });
    };
    if (threads > 0) {
        tbb::task_arena arena(threads);
        arena.execute(run);
    } else {
        run();
    }
}

}  // namespace

void Accel::intersect_packet(std::span<const Ray> rays, std::uint32_t active, std::span<Hit> hits) const {
    BOXWOOD_CHECK(rays.size() <= std::size_t(max_packet_rays) && hits.size() >= rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i)
        if (active >> i & 1u) hits[i] = intersect(rays[i]);
}

std::uint32_t Accel::occluded_packet(std::span<const Ray> rays, std::uint32_t active) const {
    BOXWOOD_CHECK(rays.size() <= std::size_t(max_packet_rays));
    std::uint32_t result = 0;
    for (std::size_t i = 0; i < rays.size(); ++i)
        if ((active >> i & 1u) && occluded(rays[i])) result |= 1u << i;
    return result;
}

std::vector<std::string> accel_names() { return {"brute", "bvh", "kdtree", "octree", "grid", "bih"}; }

std::vector<std::string> bvh_builder_names() {
    return {"median-alternate", "median-longest", "sweep-sah", "binned-sah", "sbvh"};
}

TraversalOrder parse_traversal_order(const std::string& name) {
    if (name == "distance") return TraversalOrder::distance;
    if (name == "split-axis-sign") return TraversalOrder::split_axis_sign;
    if (name == "centroid-axis") return TraversalOrder::centroid_axis;
    throw InvalidArgument("unknown traversal order '" + name +
                          "' (expected distance, split-axis-sign or centroid-axis)");
}

std::string to_string(TraversalOrder order) {
    switch (order) {
        case TraversalOrder::distance: return "distance";
        case TraversalOrder::split_axis_sign: return "split-axis-sign";
        case TraversalOrder::centroid_axis: return "centroid-axis";
    }
    return "?";
}

TriangleTest parse_triangle_test(const std::string& name) {
    if (name == "watertight") return TriangleTest::watertight;
    if (name == "moller-trumbore") return TriangleTest::moller_trumbore;
    throw InvalidArgument("unknown triangle test '" + name + "' (expected watertight or moller-trumbore)");
}

std::string to_string(TriangleTest test) {
    return test == TriangleTest::watertight ? "watertight" : "moller-trumbore";
}

TraversalKernel parse_traversal_kernel(const std::string& name) {
    if (name == "iterative") return TraversalKernel::iterative;
    if (name == "recursive") return TraversalKernel::recursive;
    throw InvalidArgument("unknown traversal kernel '" + name + "' (expected iterative or recursive)");
}

std::string to_string(TraversalKernel kernel) {
    return kernel == TraversalKernel::iterative ? "iterative" : "recursive";
}

SimdIsa parse_simd_isa(const std::string& name) {
    if (name == "auto") return SimdIsa::auto_;
    if (name == "scalar") return SimdIsa::scalar;
    if (name == "avx2") return SimdIsa::avx2;
    if (name == "avx512") return SimdIsa::avx512;
    throw InvalidArgument("unknown ISA '" + name + "' (expected auto, scalar, avx2 or avx512)");
}

std::string to_string(SimdIsa isa) {
    switch (isa) {
        case SimdIsa::auto_: return "auto";
        case SimdIsa::scalar: return "scalar";
        case SimdIsa::avx2: return "avx2";
        case SimdIsa::avx512: return "avx512";
    }
    return "?";
}

bool simd_isa_supported(SimdIsa isa) {
    switch (isa) {
        case SimdIsa::auto_:
        case SimdIsa::scalar: return true;
#if defined(__x86_64__) || defined(__i386__)
        case SimdIsa::avx2: return __builtin_cpu_supports("avx2");
        case SimdIsa::avx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#else
        case SimdIsa::avx2:
        case SimdIsa::avx512: return false;
#endif
    }
    return false;
}

SimdIsa resolve_simd_isa(SimdIsa isa) {
    if (isa != SimdIsa::auto_) return isa;
    if (simd_isa_supported(SimdIsa::avx512)) return SimdIsa::avx512;
    if (simd_isa_supported(SimdIsa::avx2)) return SimdIsa::avx2;
    return SimdIsa::scalar;
}

int resolve_bvh_width(const BuildOptions& options) {
    if (options.width != 0) return options.width;
    const bool binary_only = options.kernel != TraversalKernel::iterative || options.order != TraversalOrder::distance;
    return binary_only ? 2 : 8;
}

void BuildOptions::validate() const {
    if (!contains_name(accel_names(), accel))
        throw InvalidArgument("unknown accelerator '" + accel + "' (expected " + join_names(accel_names()) + ")");
    // Only the BVH has builders; other structures ignore the name (and report builder "").
    if (accel == "bvh" && !contains_name(bvh_builder_names(), builder))
        throw InvalidArgument("unknown BVH builder '" + builder + "' (expected " +
                              join_names(bvh_builder_names()) + ")");
    if (leaf_size < 1 || leaf_size > 1024)
        throw InvalidArgument("leaf size " + std::to_string(leaf_size) + " is out of range (1..1024)");
    if (bins < 2 || bins > 256)
        throw InvalidArgument("bin count " + std::to_string(bins) + " is out of range (2..256)");
    if (!(sbvh_budget >= 1.0f) || !(sbvh_budget <= 4.0f))
        throw InvalidArgument("SBVH reference budget must be between 1 and 4 references per triangle");
    if (!(sah_traversal_cost >= 0.0f) || !(sah_traversal_cost < 1e6f))
        throw InvalidArgument("SAH traversal cost must be a finite value >= 0");
    if (!(sah_intersection_cost > 0.0f) || !(sah_intersection_cost < 1e6f))
        throw InvalidArgument("SAH intersection cost must be a finite value > 0");
    if (threads < 0 || threads > 4096)
        throw InvalidArgument("thread count " + std::to_string(threads) + " is out of range (0..4096, 0 = all cores)");
    if (kd_max_depth < 0 || kd_max_depth > 64)
        throw InvalidArgument("kd-tree max depth " + std::to_string(kd_max_depth) + " is out of range (0..64, 0 = auto)");
    if (!(kd_max_references >= 1.0f) || !(kd_max_references <= 1000.0f))
        throw InvalidArgument("kd-tree reference cap must be between 1 and 1000 references per triangle");
    if (!(kd_empty_bonus >= 0.0f) || !(kd_empty_bonus < 1.0f))
        throw InvalidArgument("kd-tree empty-space bonus must be in [0, 1)");
    if (!(grid_lambda >= 0.01f) || !(grid_lambda <= 1000.0f))
        throw InvalidArgument("grid lambda must be a number in 0.01..1000 (cells ~ lambda x triangles)");
    if (grid_max_resolution < 1 || grid_max_resolution > 4096)
        throw InvalidArgument("grid max resolution " + std::to_string(grid_max_resolution) +
                              " is out of range (1..4096 cells per axis)");
    if (max_references < 1 || max_references > 1024)
        throw InvalidArgument("max references " + std::to_string(max_references) +
                              " is out of range (1..1024 references per triangle)");
    if (octree_leaf_size < 1 || octree_leaf_size > 1024)
        throw InvalidArgument("octree leaf size " + std::to_string(octree_leaf_size) + " is out of range (1..1024)");
    if (octree_max_depth < 0 || octree_max_depth > 32)
        throw InvalidArgument("octree max depth " + std::to_string(octree_max_depth) + " is out of range (0..32)");
    if (width != 0 && width != 2 && width != 4 && width != 8)
        throw InvalidArgument("BVH width " + std::to_string(width) + " is not 0 (auto), 2, 4 or 8");
    if (width > 2 && kernel != TraversalKernel::iterative)
        throw InvalidArgument("BVH width " + std::to_string(width) +
                              " has only the iterative kernel (the recursive one needs width 2)");
    if (width > 2 && order != TraversalOrder::distance)
        throw InvalidArgument("BVH width " + std::to_string(width) + " orders children by distance only (order '" +
                              to_string(order) + "' needs width 2)");
    if (!simd_isa_supported(isa))
        throw InvalidArgument("ISA '" + to_string(isa) + "' is not supported by this CPU (or this build)");
}

std::unique_ptr<Accel> build_accel(std::span<const Triangle> triangles, const BuildOptions& options) {
    options.validate();
    if (options.accel == "brute") return std::make_unique<BruteForce>(triangles, options.triangle_test);
    if (options.accel == "kdtree") return std::make_unique<KdTree>(triangles, options);
    if (options.accel == "bih") return std::make_unique<Bih>(triangles, options);
    if (options.accel == "grid") return std::make_unique<Grid>(triangles, options);
    if (options.accel == "octree") return std::make_unique<Octree>(triangles, options);
    if (resolve_bvh_width(options) == 2) return std::make_unique<Bvh>(triangles, options);
    return std::make_unique<WideBvh>(triangles, options);
}

bool is_coherent_run(std::span<const Ray> rays) {
    if (rays.size() < 2) return false;
    const Ray& r0 = rays[0];
    for (const Ray& r : rays.subspan(1)) {
        if (!(r.org == r0.org)) return false;
        if (std::signbit(r.dir.x) != std::signbit(r0.dir.x) || std::signbit(r.dir.y) != std::signbit(r0.dir.y) ||
            std::signbit(r.dir.z) != std::signbit(r0.dir.z))
            return false;
    }
    return true;
}

namespace {

/// Runs body(first, count) over the runs of max_packet_rays consecutive rays of [0, n), on
/// `threads` threads; returns how many rays ran as coherent packets.
template <typename Body>
std::size_t for_each_run(std::span<const Ray> rays, int threads, bool packets, Body&& body) {
    const std::size_t n = rays.size(), run = std::size_t(max_packet_rays);
    std::atomic<std::size_t> packed{0};
    parallel_chunks((n + run - 1) / run, threads, [&](std::size_t k) {
        const std::size_t first = k * run, count = std::min(run, n - first);
        const bool coherent = packets && is_coherent_run(rays.subspan(first, count));
        if (coherent) packed.fetch_add(count, std::memory_order_relaxed);
        body(first, count, coherent);
    });
    return packed.load();
}

}  // namespace

std::size_t Accel::intersect_batch(std::span<const Ray> rays, std::span<Hit> hits, int threads, bool packets) const {
    BOXWOOD_CHECK(rays.size() == hits.size());
    return for_each_run(rays, threads, packets, [&](std::size_t first, std::size_t count, bool coherent) {
        if (coherent) {
            intersect_packet(rays.subspan(first, count), (1u << count) - 1u, hits.subspan(first, count));
        } else {
            for (std::size_t i = first; i < first + count; ++i) hits[i] = intersect(rays[i]);
        }
    });
}

std::size_t Accel::occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> result, int threads,
                                  bool packets) const {
    BOXWOOD_CHECK(rays.size() == result.size());
    return for_each_run(rays, threads, packets, [&](std::size_t first, std::size_t count, bool coherent) {
        if (coherent) {
            const std::uint32_t occ = occluded_packet(rays.subspan(first, count), (1u << count) - 1u);
            for (std::size_t i = 0; i < count; ++i) result[first + i] = std::uint8_t(occ >> i & 1u);
        } else {
            for (std::size_t i = first; i < first + count; ++i) result[i] = occluded(rays[i]) ? 1 : 0;
        }
    });
}

}  // namespace boxwood
