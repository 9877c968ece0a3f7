#pragma once
/// \file split_reference.h
/// Splitting one triangle reference at an axis-aligned plane, for spatial-split builders: the
/// bounds of the triangle's part on each side, conservative (every point of the triangle on
/// that side and inside the reference's box lies in the returned box, whatever the rounding).
#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <utility>

#include "boxwood/core/bbox.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood::bvh {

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
/// the plane. A crossing lies exactly on the plane (its `axis` coordinate is pos); on the other
/// axes it is computed in float as a + s (b - a), s = (pos - a_axis) / (b_axis - a_axis). That
/// takes six roundings, each within 2^-24 of a value no larger than S = |a_k| + |b_k| (|s| <= 1),
/// so the result is within 8 * 2^-24 S of the exact point, plus a few subnormal steps. It is
/// padded by 2^-20 S + FLT_MIN, twice that, so the padded bounds' own rounding keeps them outside
/// the point; then clamped to the edge's own range (which contains the exact point). Where the
/// operands could overflow (coordinates near FLT_MAX), the edge's range itself is used.
/// The bounds of those corners contain the side's part of the whole triangle; intersecting with
/// `box` (which contains the reference's part) keeps that true for the part. (A double version
/// with outward rounding to float built the diorama's sbvh 1.9x slower, for boxes a few float
/// steps tighter.)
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
            const float d = vb - va, s = (pos - va) / d;
            Vec3 lo, hi;
            for (int k = 0; k < 3; ++k) {
                if (k == axis) {
                    lo[k] = hi[k] = pos;
                    continue;
                }
                const float ak = a[k], bk = b[k], low = std::min(ak, bk), high = std::max(ak, bk);
                const float pad = (std::fabs(ak) + std::fabs(bk)) * 0x1p-20f + std::numeric_limits<float>::min();
                // With d and pad finite, x is finite (|bk - ak| <= |ak| + |bk|); x -+ pad may
                // round to -+inf, which the comparisons below turn into the edge's bound.
                const bool bounded = std::isfinite(d) && std::isfinite(pad);
                const float x = ak + s * (bk - ak), below = x - pad, above = x + pad;
                lo[k] = bounded && below >= low ? below : low;
                hi[k] = bounded && above <= high ? above : high;
            }
            left.extend(lo).extend(hi);
            right.extend(lo).extend(hi);
        }
    }
    return {intersect_boxes(left, box), intersect_boxes(right, box)};
}

}  // namespace boxwood::bvh
