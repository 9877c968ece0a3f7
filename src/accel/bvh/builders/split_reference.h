#pragma once
/// \file split_reference.h
/// Splitting one triangle reference at an axis-aligned plane, for spatial-split builders: the
/// bounds of the triangle's part on each side, conservative (every point of the triangle on
/// that side and inside the reference's box lies in the returned box, whatever the rounding).
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <utility>

#include "boxwood/core/bbox.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood::bvh {

/// The next float towards -inf / +inf of a finite f (bit steps; std::nextafter is a libm call
/// and this runs for every reference chopped at every plane).
inline float next_float_down(float f) {
    if (f == 0.0f) return -std::numeric_limits<float>::denorm_min();
    const auto bits = std::bit_cast<std::uint32_t>(f);
    return std::bit_cast<float>(f > 0.0f ? bits - 1 : bits + 1);
}
inline float next_float_up(float f) { return -next_float_down(-f); }

/// The largest float <= x (x finite, within float range).
inline float float_at_or_below(double x) {
    const float f = float(x);
    return double(f) > x ? next_float_down(f) : f;
}
/// The smallest float >= x (x finite, within float range).
inline float float_at_or_above(double x) {
    const float f = float(x);
    return double(f) < x ? next_float_up(f) : f;
}

/// Box intersection; empty (BBox{}) when the boxes do not overlap.
inline BBox intersect_boxes(const BBox& a, const BBox& b) {
    BBox out{max(a.lo, b.lo), min(a.hi, b.hi)};
    return out.is_empty() ? BBox{} : out;
}

/// Splits the reference (tri, box) at plane `axis` = pos. `box` must contain the part of tri
/// the reference stands for; the results contain that part's points with coordinate <= pos
/// (first) and >= pos (second). Either may be empty when the part lies on one side only.
///
/// Why it is conservative: the triangle's part on one side of the plane is a convex polygon
/// whose corners are the triangle's vertices on that side and the points where its edges cross
/// the plane. A crossing lies exactly on the plane (its `axis` coordinate is pos) and, on the
/// other axes, is computed in double, padded by far more than the few double roundings it took
/// and rounded outwards to float, then clamped to the edge's own float range (which contains the
/// exact point). The bounds of those corners contain the side's part of the whole triangle;
/// intersecting with `box` (which contains the reference's part) keeps that true for the part.
inline std::pair<BBox, BBox> split_reference(const Triangle& tri, const BBox& box, int axis, float pos) {
    BBox left, right;
    const Vec3 v[3] = {tri.p0, tri.p1, tri.p2};
    for (int i = 0; i < 3; ++i) {
        const Vec3& a = v[i];
        const Vec3& b = v[(i + 1) % 3];
        const float va = a[axis], vb = b[axis];
        if (va <= pos) left.extend(a);
        if (va >= pos) right.extend(a);
        if ((va < pos && vb > pos) || (va > pos && vb < pos)) {
            // (pos - va) / (vb - va) is in (0, 1); the crossing is a + s (b - a).
            const double s = (double(pos) - double(va)) / (double(vb) - double(va));
            Vec3 lo, hi;
            for (int k = 0; k < 3; ++k) {
                if (k == axis) {
                    lo[k] = hi[k] = pos;
                    continue;
                }
                const double ak = a[k], bk = b[k];
                const double x = ak + s * (bk - ak);
                // A handful of roundings, each within 2^-53 of values no larger than |a|+|b|.
                const double pad = (std::fabs(ak) + std::fabs(bk)) * 0x1p-45;
                lo[k] = std::max(float_at_or_below(x - pad), std::min(a[k], b[k]));
                hi[k] = std::min(float_at_or_above(x + pad), std::max(a[k], b[k]));
            }
            left.extend(lo).extend(hi);
            right.extend(lo).extend(hi);
        }
    }
    return {intersect_boxes(left, box), intersect_boxes(right, box)};
}

}  // namespace boxwood::bvh
