#pragma once
/// \file brute_force.h
/// The O(n) reference: tests every triangle. The oracle for every test; `--accel brute`.
#include <vector>

#include "boxwood/accel/accel.h"

namespace boxwood {

/// Tests every non-degenerate triangle for every ray. Closest hit keeps the smallest t
/// (ties go to the lowest primitive id); any hit stops at the first.
class BruteForce final : public Accel {
public:
    BruteForce(std::span<const Triangle> triangles, TriangleTest test);

    Hit intersect(const Ray& ray) const override;
    bool occluded(const Ray& ray) const override;
    Hit intersect_counted(const Ray& ray, TraversalCounters& counters) const override;
    AccelStats stats() const override { return stats_; }

private:
    template <TriangleTest Test>
    Hit intersect_impl(const Ray& ray) const;
    template <TriangleTest Test>
    bool occluded_impl(const Ray& ray) const;

    std::vector<Triangle> triangles_;     ///< non-degenerate triangles only
    std::vector<std::uint32_t> prim_ids_; ///< their primitive ids
    TriangleTest test_;
    AccelStats stats_;
};

}  // namespace boxwood
