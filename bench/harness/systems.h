#pragma once
/// \file systems.h
/// A "system" is one row of the benchmark: a built structure plus the kernel that answers rays
/// (boxwood's fast kernel, its recursive twin, an order policy, brute force, Embree single-ray,
/// Embree 16-wide packets). Every system answers the same work-item interface, so one timing
/// loop drives them all.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "workloads.h"

namespace boxwood::bench {

/// Where one pass writes its answers: hits for closest-hit workloads, bytes for any-hit ones.
struct PassOutput {
    std::span<Hit> hits;
    std::span<std::uint8_t> occluded;
};

class System {
public:
    virtual ~System() = default;

    // Row identity (DESIGN.md s.5 `results`).
    std::string system;        ///< boxwood | embree
    std::string accel;         ///< brute | bvh (boxwood); bvh (embree)
    std::string builder;       ///< boxwood builder, or Embree's build quality
    std::string kernel;        ///< single (the fastest one-ray path) | bvh2 | wideW-ISA | recursive | packet8 | packet16
    std::string order;         ///< boxwood BVH child order; "" otherwise
    std::string triangle_test; ///< watertight | moller-trumbore | embree's own
    std::optional<int> width;  ///< boxwood BVH children per node (2, 4, 8)
    std::string isa;           ///< boxwood BVH node test ISA (scalar, avx2, avx512)
    int threads = 1;

    // Build results.
    std::vector<double> build_ms;  ///< every build repetition
    std::optional<double> sah_cost;
    std::optional<std::uint64_t> bytes, nodes, leaves, max_depth;
    /// Brute force: timed on every k-th ray only (1 = every ray).
    bool sampled = false;

    /// False for workloads the row does not run (packets: primary only).
    virtual bool supports(const Workload& workload) const { return true; }
    /// Called once per workload before its passes (packets precompute their grouping here).
    virtual void prepare(const Workload& workload) {}
    /// Number of independent work items for `workload` (a ray, or a packet).
    virtual std::size_t work_items(const Workload& workload) const { return workload.rays.size(); }
    /// Traces work items [begin, end) of `workload` into `out`.
    virtual void trace(const Workload& workload, std::size_t begin, std::size_t end, PassOutput out) const = 0;

    /// One ray, for the checks (outside timing).
    virtual Hit intersect_one(const Ray& ray) const = 0;
    virtual bool occluded_one(const Ray& ray) const = 0;
    /// Work counters for one ray; false if the system cannot count.
    virtual bool count_one(const Ray& ray, TraversalCounters& counters) const { return false; }

    std::string label() const;
};

/// boxwood: `options` selects the structure, builder, kernel and order; built `build_reps`
/// times (median reported), on options.threads threads.
std::unique_ptr<System> make_boxwood_system(std::span<const Triangle> triangles, const BuildOptions& options,
                                            int build_reps, double build_budget_ms);

/// boxwood's packet row `packet<lanes>` (lanes 8 or 16): the structure `options` builds,
/// answered through Accel::intersect_packet on 4x(lanes/4) pixel tiles of the primary image
/// (`lanes` consecutive rays of a ray file).
std::unique_ptr<System> make_boxwood_packet_system(std::span<const Triangle> triangles, const BuildOptions& options,
                                                   int lanes, int build_reps, double build_budget_ms);

/// Embree handles shared by the single-ray and packet rows of one build.
struct EmbreeScene;

/// Builds an Embree scene on `threads` threads (device + scene + commit are timed).
/// Throws Error when this build has no Embree.
std::shared_ptr<EmbreeScene> build_embree_scene(std::span<const Triangle> triangles, int threads,
                                                int build_reps, double build_budget_ms);
/// rtcIntersect1 / rtcOccluded1 rows over a built scene.
std::unique_ptr<System> make_embree_single(std::shared_ptr<EmbreeScene> scene);
/// rtcIntersect16 on 4x4 pixel tiles of the primary image (16 consecutive rays elsewhere).
std::unique_ptr<System> make_embree_packet16(std::shared_ptr<EmbreeScene> scene);
/// Embree's version, ISA and packet support, for the report (empty object without Embree).
std::string embree_version();
bool embree_native_ray16();

}  // namespace boxwood::bench
