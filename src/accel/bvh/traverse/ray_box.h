#pragma once
/// \file ray_box.h
/// The slab test with per-ray precomputation, robust for axis-parallel and -0.0 directions.
#include <cmath>
#include <cstdint>

#include "boxwood/accel/bvh/bvh_node.h"
#include "boxwood/core/ray.h"

namespace boxwood::bvh {

/// gamma(n) = n*eps/(1 - n*eps), eps = 2^-24 (the float error bound of n roundings).
constexpr float gamma_bound(int n) { return float(n) * 0x1p-24f / (1.0f - float(n) * 0x1p-24f); }
/// Ize 2013 ("Robust BVH ray traversal") scales each slab's exit distance by 1 + 2*gamma(3), so
/// rounding never loses a box the exact ray touches. We fold the factor into a per-ray "far"
/// reciprocal instead, which takes one multiply off every box test; its own rounding costs one
/// more eps, so we use 1 + 2*gamma(5) to stay conservative.
inline constexpr float slab_exit_scale = 1.0f + 2.0f * gamma_bound(5);
/// The same margin on entries (shrunk towards the origin), so a box whose exact entry equals
/// the closest hit so far is still visited and exact ties resolve to the lowest primitive id
/// in the BVH as in brute force.
inline constexpr float slab_entry_scale = 1.0f - 2.0f * gamma_bound(5);

/// Per-ray constants of the slab test, computed once per ray.
struct RayBoxPrecomp {
    float org[3];
    float inv_dir_near[3];  ///< inv_dir * slab_entry_scale: the conservative reciprocal for entries
    float inv_dir_far[3];   ///< inv_dir * slab_exit_scale: the conservative reciprocal for exits
    std::uint32_t negative[3];  ///< 1 where the reciprocal direction is negative (incl. -0.0 -> -inf)

    explicit RayBoxPrecomp(const Ray& ray) {
        for (int a = 0; a < 3; ++a) {
            org[a] = ray.org[a];
            const float inv_dir = 1.0f / ray.dir[a];  // +-inf for a zero component: IEEE, no fast-math
            inv_dir_near[a] = inv_dir * slab_entry_scale;
            inv_dir_far[a] = inv_dir * slab_exit_scale;
            // The sign bit of the reciprocal, not d >= 0: -0.0 must select the far plane first.
            negative[a] = std::signbit(inv_dir) ? 1u : 0u;
        }
    }
};

/// Slab test of a node's box against [tmin, tmax]. On a hit, t_entry is the entry distance
/// (>= tmin). A NaN from 0 * inf (origin on a slab plane of an axis-parallel ray) is ignored by
/// the comparisons, so it counts as inside that slab and can never turn a hit into a miss.
/// Entries and exits use the shrunk and enlarged reciprocals (slab_entry_scale, slab_exit_scale).
[[gnu::always_inline]] inline bool intersect_box(const BvhNode& node, const RayBoxPrecomp& r, float tmin,
                                                 float tmax, float& t_entry) {
    float t0 = tmin, t1 = infinity;
    for (int a = 0; a < 3; ++a) {
        const float near_plane = r.negative[a] ? node.hi[a] : node.lo[a];
        const float far_plane = r.negative[a] ? node.lo[a] : node.hi[a];
        const float t_near = (near_plane - r.org[a]) * r.inv_dir_near[a];
        const float t_far = (far_plane - r.org[a]) * r.inv_dir_far[a];
        t0 = t_near > t0 ? t_near : t0;
        t1 = t_far < t1 ? t_far : t1;
    }
    t1 = tmax < t1 ? tmax : t1;
    t_entry = t0;
    return t0 <= t1;
}

}  // namespace boxwood::bvh

