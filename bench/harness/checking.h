#pragma once
/// \file checking.h
/// Checks a system's answers against the brute-force reference on a sample of each workload
/// before anything is timed, and compares systems with each other. The tolerance is the test
/// suites': the same primitive, or both hit with t within 1e-5 relative (an exact tie between
/// triangles). A mismatch where either answer lies within 1e-4 (barycentric) of a triangle edge or
/// within 1e-4 relative of tmin/tmax is "tolerated" (systems with other triangle tests may round
/// such rays the other way), and so is one that brute force with the system's own kind of triangle
/// test gives too (say a ray grazing a triangle, whose t the tests round 5.4e-4 apart); any other
/// mismatch makes the system wrong.
#include <cstdint>
#include <vector>

#include "boxwood/accel/brute_force.h"
#include "systems.h"
#include "workloads.h"

namespace boxwood::bench {

/// The brute-force answers on a sample of one workload.
struct Reference {
    std::vector<std::uint32_t> indices;  ///< sampled ray indices
    std::vector<Hit> hits;               ///< closest hit of each sampled ray (any-hit too)
    std::vector<std::uint8_t> occluded;  ///< any-hit workloads: occlusion of each sampled ray
};

/// Counts from one check.
struct CheckResult {
    std::uint64_t rays = 0, agree = 0, tolerated = 0, wrong = 0;
    bool ok() const { return wrong == 0; }
};

/// Brute force on up to max_rays evenly spaced rays of `workload`, on all threads.
Reference make_reference(const BruteForce& brute, const Workload& workload, std::size_t max_rays);

/// The system's answers on the reference's rays, classified. `own_test`: brute force with the
/// system's kind of triangle test (Moller-Trumbore for a system that is not watertight), or null.
CheckResult check_against(const System& system, const Workload& workload, const Reference& reference,
                          const BruteForce* own_test = nullptr);

/// True when two closest hits agree (same prim, both miss, or a tie in t).
bool hits_agree(const Hit& a, const Hit& b);

}  // namespace boxwood::bench
