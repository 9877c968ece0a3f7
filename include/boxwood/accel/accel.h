#pragma once
/// \file accel.h
/// The one interface every acceleration structure answers (closest hit, any hit; one ray or a
/// batch), its build options and its statistics.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "boxwood/core/ray.h"
#include "boxwood/geometry/intersect_triangle.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood {

/// Front-to-back child order used by BVH traversal.
enum class TraversalOrder : std::uint8_t {
    distance,         ///< nearest child entry distance first
    split_axis_sign,  ///< ray direction sign on the node's split axis
    centroid_axis,    ///< sign on the axis where the children's centroids lie farthest apart
};

/// Which traversal code runs.
enum class TraversalKernel : std::uint8_t {
    iterative,  ///< the fast loop with a fixed-size stack
    recursive,  ///< the textbook recursive traversal (reference structure)
};

/// SIMD instruction set of the wide BVH's node test. `auto_` picks the fastest the CPU has.
enum class SimdIsa : std::uint8_t {
    auto_,   ///< avx512 if the CPU has it, else avx2, else scalar
    scalar,  ///< plain C++ loops over the node's children (the reference twin of the SIMD tests)
    avx2,    ///< 4/8 child boxes per AVX2 instruction
    avx512,  ///< AVX-512 (F + VL) compares into mask registers
};

/// Everything that selects and tunes an accelerator. Defaults are the documented ones.
struct BuildOptions {
    std::string accel = "bvh";           ///< brute | bvh | kdtree | octree | grid | bih
    std::string builder = "binned-sah";  ///< BVH only: median-alternate | median-longest | sweep-sah | binned-sah | sbvh
    int leaf_size = 4;                   ///< BVH median: split while a node holds more; SAH: see docs; BIH too
    int bins = 32;                       ///< binned-sah, sbvh: bins per axis (2..256)
    float sbvh_budget = 1.3f;            ///< sbvh: at most this many leaf references per triangle (1..4)
    float sah_traversal_cost = 1.0f;     ///< SAH cost of one node traversal (build only)
    float sah_intersection_cost = 1.0f;  ///< SAH cost of one triangle test (build only)
    TraversalOrder order = TraversalOrder::distance;
    TraversalKernel kernel = TraversalKernel::iterative;
    TriangleTest triangle_test = TriangleTest::watertight;
    int threads = 0;                     ///< build threads; 0 = all cores
    int kd_max_depth = 0;                ///< kdtree: depth cap (1..64); 0 = 8 + 1.3 log2(n), at most 64
    float kd_max_references = 8.0f;      ///< kdtree: cap on references per triangle over the whole tree (1..1000)
    float kd_empty_bonus = 0.2f;         ///< kdtree: SAH cost discount for a split with an empty side [0, 1)
    float grid_lambda = 4.0f;            ///< grid: about lambda x N cells (0.01..1000)
    int grid_max_resolution = 512;       ///< grid: at most this many cells per axis (1..4096)
    int max_references = 32;             ///< grid, octree: at most this x N triangle references (1..1024)
    int octree_leaf_size = 8;            ///< octree: subdivide while a cell holds more (1..1024)
    int octree_max_depth = 24;           ///< octree: root = 0, no cell deeper (0..32)
    /// bvh: children per node: 2 (binary, scalar kernels), 4 or 8 (wide, SIMD node tests), or
    /// 0 = auto: 8 with the iterative kernel and distance order, else 2 (the binary BVH is the
    /// only one with the recursive kernel and the other orders). See resolve_bvh_width().
    int width = 0;
    SimdIsa isa = SimdIsa::auto_;        ///< bvh width 4/8: node test ISA (the CPU must have it)

    /// Throws InvalidArgument naming the parameter if a value is out of range or unknown.
    void validate() const;
};

/// The BVH width `options` selects (options.width, or the auto rule for 0).
int resolve_bvh_width(const BuildOptions& options);

/// Statistics every accelerator reports (DESIGN.md s.3, s.5 `stats --json`).
struct AccelStats {
    std::string accel;
    std::string builder;          ///< "" for structures without builders
    std::uint64_t triangles = 0;  ///< all input triangles
    std::uint64_t degenerate = 0; ///< zero-area or non-finite triangles kept out of the structure
    std::uint64_t nodes = 0;      ///< inner + leaf nodes
    std::uint64_t leaves = 0;
    std::uint64_t max_depth = 0;  ///< root = depth 0
    std::uint64_t bytes = 0;      ///< memory of the structure (nodes + reordered triangles + ids)
    double build_ms = 0.0;
    double sah_cost = 0.0;        ///< DESIGN.md s.3: traversal and intersection costs fixed at 1
    // Optional, for structures that may reference a triangle from several leaves (0 = not reported).
    std::uint64_t references = 0;          ///< triangle references over all leaves
    std::uint64_t depth_limit = 0;         ///< the depth cap the build ran with
    std::uint64_t depth_limit_leaves = 0;  ///< leaves made because the depth cap was reached
    std::uint64_t reference_limit_leaves = 0;  ///< leaves made because the reference cap was reached
    // Grid and octree only; 0 elsewhere.
    std::uint64_t reference_cap = 0; ///< the cap on references (max_references x kept triangles)
    bool capped = false;              ///< the reference cap or the depth cap limited the structure
    std::uint64_t empty_leaves = 0;   ///< cells/leaves holding no triangle
    int resolution[3] = {0, 0, 0};    ///< grid: cells per axis
    int width = 0;                ///< bvh: children per node (2, 4, 8); 0 for brute force
    std::string isa;              ///< bvh: the node test's ISA (scalar, avx2, avx512); "" for brute
};

/// The most rays one intersect_packet / occluded_packet call takes.
inline constexpr int max_packet_rays = 16;

/// True when `rays` (one run of a batch) share one origin and the signs of their direction
/// components: camera rays of a pinhole, shadow rays from one point. A cheap test (the rays'
/// own bytes) of whether a packet's frustum will be tight, so packets pay off.
bool is_coherent_run(std::span<const Ray> rays);

/// Per-ray work counters for the cost heatmap and the benchmark's node/triangle counts.
struct TraversalCounters {
    std::uint64_t nodes_visited = 0;
    std::uint64_t triangles_tested = 0;
};

/// An acceleration structure over a fixed triangle array. Thread-safe for concurrent queries.
class Accel {
public:
    virtual ~Accel() = default;

    /// Closest hit with t in [ray.tmin, ray.tmax]; prim = invalid_prim on a miss.
    virtual Hit intersect(const Ray& ray) const = 0;
    /// True if anything lies in [ray.tmin, ray.tmax]; stops at the first hit found.
    virtual bool occluded(const Ray& ray) const = 0;
    /// intersect() with work counting (slower; for heatmaps and statistics).
    virtual Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const = 0;

    /// A packet: up to max_packet_rays rays traced together. hits[i] = intersect(rays[i]) for
    /// every lane i < rays.size() whose bit is set in `active` (other lanes are left as they
    /// are); hits.size() must be >= rays.size(). The answers are those of intersect(), bit for
    /// bit, whatever the rays: the wide BVH traces coherent lanes together (8 lanes when
    /// rays.size() <= 8, else 16; docs/accel.md), other structures loop over intersect().
    virtual void intersect_packet(std::span<const Ray> rays, std::uint32_t active, std::span<Hit> hits) const;
    /// Occlusion of a packet: bit i of the result is set when lane i is active and occluded().
    virtual std::uint32_t occluded_packet(std::span<const Ray> rays, std::uint32_t active) const;

    /// Many rays on `threads` threads (0 = all cores). hits.size() must equal rays.size().
    /// With `packets`, each run of max_packet_rays consecutive rays that is_coherent_run() goes
    /// through intersect_packet(), the others one by one; the answers are the same either way.
    /// Returns the number of rays traced in packets.
    std::size_t intersect_batch(std::span<const Ray> rays, std::span<Hit> hits, int threads = 0,
                                bool packets = true) const;
    /// Many occlusion queries; result[i] = 1 if rays[i] is occluded, else 0. Packets as above.
    std::size_t occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> result, int threads = 0,
                               bool packets = true) const;

    virtual AccelStats stats() const = 0;
};

/// Builds the accelerator named by options.accel over `triangles` (primitive id = index).
/// Degenerate triangles are skipped and counted. Throws InvalidArgument on bad options.
std::unique_ptr<Accel> build_accel(std::span<const Triangle> triangles, const BuildOptions& options);

/// Names accepted for BuildOptions::accel, builder, and the order/test parsers below.
std::vector<std::string> accel_names();
std::vector<std::string> bvh_builder_names();
TraversalOrder parse_traversal_order(const std::string& name);  ///< distance|split-axis-sign|centroid-axis
std::string to_string(TraversalOrder order);
TriangleTest parse_triangle_test(const std::string& name);      ///< watertight|moller-trumbore
std::string to_string(TriangleTest test);
TraversalKernel parse_traversal_kernel(const std::string& name); ///< iterative|recursive
std::string to_string(TraversalKernel kernel);
SimdIsa parse_simd_isa(const std::string& name);                  ///< auto|scalar|avx2|avx512
std::string to_string(SimdIsa isa);
/// True if this CPU (and this build) can run the ISA's kernels; auto_ and scalar always.
bool simd_isa_supported(SimdIsa isa);
/// auto_ -> the fastest ISA this CPU has; any other value unchanged.
SimdIsa resolve_simd_isa(SimdIsa isa);

}  // namespace boxwood
