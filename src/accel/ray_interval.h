#pragma once
/// \file ray_interval.h
/// Conservative ray parameter intervals for the space-subdividing structures (kD-tree, BIH):
/// every float distance to a plane is widened so that rounding never loses a cell the exact ray
/// touches, and the early-out compares with a margin wide enough to absorb the triangle test's
/// own rounding of t, so that exact ties still resolve to the lowest primitive id.
#include <cmath>
#include <limits>

#include "boxwood/core/bbox.h"
#include "boxwood/core/ray.h"

namespace boxwood::interval {

/// Relative widening of a plane distance: (plane - org) * (1 / dir) is three roundings; 2^-20
/// (about 16 ulps) covers them with room to spare.
inline constexpr float plane_margin = 0x1p-20f;
/// Relative margin of the early-out: a cell is skipped only when it starts beyond the closest
/// hit by more than this fraction. The watertight test keeps t in float only while at most 10
/// bits cancel (else it recomputes in double), so its t is within about 2^-12 of the exact
/// distance; 2^-9 is wider still. Skipping less only costs a few extra cell visits.
inline constexpr float cutoff_margin = 0x1p-9f;

/// A value >= x (larger), or NaN if x is NaN; +-inf stay as they are.
[[gnu::always_inline]] inline float widen_up(float x) {
    return x * (x > 0.0f ? 1.0f + plane_margin : 1.0f - plane_margin);
}
/// A value <= x (smaller), or NaN if x is NaN.
[[gnu::always_inline]] inline float widen_down(float x) {
    return x * (x > 0.0f ? 1.0f - plane_margin : 1.0f + plane_margin);
}

/// True when a cell entered at `t_entry` (a lower bound of its exact entry) cannot hold a hit
/// whose computed t is <= best_t. NaN entries are never skipped.
[[gnu::always_inline]] inline bool starts_after(float t_entry, float best_t) {
    return t_entry - std::fabs(t_entry) * cutoff_margin > best_t;
}

/// Per-ray constants.
struct IntervalRay {
    float org[3];
    float dir[3];
    /// 1/dir, +-inf for a zero component (IEEE, no fast-math). For a tiny one whose reciprocal
    /// overflows (|dir| < 2^-128, denormals) +-FLT_MAX instead: (plane - org) * inv_dir then
    /// keeps the sign of the exact distance but understates its size (see plane_distance).
    float inv_dir[3];
    bool overflow[3];  ///< inv_dir was clamped to +-FLT_MAX

    explicit IntervalRay(const Ray& ray) {
        for (int a = 0; a < 3; ++a) {
            org[a] = ray.org[a];
            dir[a] = ray.dir[a];
            inv_dir[a] = 1.0f / ray.dir[a];
            overflow[a] = std::isinf(inv_dir[a]) && ray.dir[a] != 0.0f;
            if (overflow[a]) inv_dir[a] = std::copysign(std::numeric_limits<float>::max(), inv_dir[a]);
        }
    }
};

/// Bounds lo <= (plane - org[a]) / dir[a] <= hi of the exact distance to a plane, from its float
/// estimate t = (plane - org[a]) * inv_dir[a] (NaN for an origin on the plane of a zero
/// component: the callers' comparisons then ignore it). With a clamped reciprocal the estimate
/// has the right sign and at most the right size, so the bound away from 0 is infinite.
[[gnu::always_inline]] inline void plane_distance(float t, const IntervalRay& r, int a, float& lo, float& hi) {
    lo = widen_down(t);
    hi = widen_up(t);
    if (r.overflow[a]) [[unlikely]] {
        if (t > 0.0f) hi = infinity;
        if (t < 0.0f) lo = -infinity;
    }
}

/// Clips [t0, t1] to the box with widened slab distances. A NaN from 0 * inf (origin on a slab
/// plane of an axis-parallel ray) is ignored by the comparisons, so it counts as inside.
/// Returns false when the interval is empty.
inline bool clip_to_box(const BBox& box, const IntervalRay& r, float& t0, float& t1) {
    for (int a = 0; a < 3; ++a) {
        const bool negative = std::signbit(r.inv_dir[a]);
        const float near_plane = negative ? box.hi[a] : box.lo[a];
        const float far_plane = negative ? box.lo[a] : box.hi[a];
        float lo, hi, t_near, t_far;
        plane_distance((near_plane - r.org[a]) * r.inv_dir[a], r, a, t_near, hi);
        plane_distance((far_plane - r.org[a]) * r.inv_dir[a], r, a, lo, t_far);
        t0 = t_near > t0 ? t_near : t0;
        t1 = t_far < t1 ? t_far : t1;
    }
    return t0 <= t1;
}

}  // namespace boxwood::interval
