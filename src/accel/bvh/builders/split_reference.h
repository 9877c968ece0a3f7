#pragma once
/// \file split_reference.h
/// Chopping one triangle reference at axis-aligned planes, for spatial-split builders: the
/// bounds of the triangle's part between each pair of planes, conservative (every point of the
/// triangle there and inside the reference's box lies in the returned box, whatever the rounding).
#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <utility>

#include "boxwood/core/bbox.h"
#include "boxwood/core/simd/float4.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood::bvh {

/// Box intersection; empty (BBox{}) when the boxes do not overlap.
inline BBox intersect_boxes(const BBox& a, const BBox& b) {
    BBox out{max(a.lo, b.lo), min(a.hi, b.hi)};
    return out.is_empty() ? BBox{} : out;
}

/// The box of where edge ab crosses plane `axis` = pos (va = a[axis] and vb = b[axis] strictly on
/// either side of pos), from `inv` = 1 / (vb - va) computed in float.
///
/// The point's `axis` coordinate is pos; on the other axes it is a + s (b - a), s = (pos - va) *
/// inv. That takes seven roundings, each within 2^-24 of a value no larger than S = |a_k| + |b_k|
/// (|s| <= 1), so the result is within 9 * 2^-24 S of the exact point, plus a few subnormal
/// steps. It is padded by 2^-20 S + FLT_MIN, more than that and the padded bounds' own rounding,
/// then clamped to the edge's own range (which contains the exact point). Where the operands
/// could overflow (coordinates near FLT_MAX, edges longer than 2^126 or shorter than 2^-128 on
/// `axis`), the edge's range itself is used. (A double version with outward rounding to float
/// built the diorama's sbvh 1.9x slower, for boxes a few float steps tighter.)
inline void crossing_bounds(const Vec3& a, const Vec3& b, int axis, float pos, float va, float inv, Vec3& lo,
                            Vec3& hi) {
    const float s = (pos - va) * inv;
    for (int k = 0; k < 3; ++k) {
        if (k == axis) {
            lo[k] = hi[k] = pos;
            continue;
        }
        const float ak = a[k], bk = b[k], low = std::min(ak, bk), high = std::max(ak, bk);
        const float pad = (std::fabs(ak) + std::fabs(bk)) * 0x1p-20f + std::numeric_limits<float>::min();
        // A normal inv (so vb - va neither overflowed nor was shorter than 2^-128, whose
        // reciprocal is inf, nor left 1 / (vb - va) subnormal, which would lose its relative
        // precision) and a finite pad keep x finite (|bk - ak| <= |ak| + |bk|) and within the
        // bound; x -+ pad may round to -+inf, which the comparisons below turn into the edge's
        // bound.
        const bool bounded = std::isnormal(inv) && std::isfinite(pad);
        const float x = ak + s * (bk - ak), below = x - pad, above = x + pad;
        lo[k] = bounded && below >= low ? below : low;
        hi[k] = bounded && above <= high ? above : high;
    }
}

/// The reference (tri, box) chopped at the planes `planes[first + 1] .. planes[last]` (on
/// `axis`, increasing; no other entry of `planes` is read): out[b] for first <= b <= last bounds
/// the part of the reference between planes[b] and planes[b + 1], the outer two slabs open
/// (below planes[first + 1], above planes[last]); empty where none lies there. `box` must
/// contain the part of tri the reference stands for. Each crossing is made once per edge and
/// plane (the spatial binning chops every straddling reference at all its planes).
///
/// Why it is conservative: the triangle's part in a slab is a convex polygon whose corners are
/// the triangle's vertices in the (closed) slab and the points where its edges cross the slab's
/// planes, each held by its crossing_bounds() box. The bounds of those corners contain the
/// slab's part of the whole triangle; intersecting with `box` (which contains the reference's
/// part) keeps that true for the part.
inline void chop_reference(const Triangle& tri, const BBox& box, int axis, const float* planes, int first, int last,
                           BBox* out) {
    for (int b = first; b <= last; ++b) out[b] = BBox{};
    const Vec3 v[3] = {tri.p0, tri.p1, tri.p2};
    for (const Vec3& p : v) {
        const float x = p[axis];
        for (int b = first; b <= last; ++b)
            if ((b == first || x >= planes[b]) && (b == last || x <= planes[b + 1])) out[b].extend(p);
    }
    for (int i = 0; i < 3; ++i) {
        const Vec3& a = v[i];
        const Vec3& b = v[(i + 1) % 3];
        const float va = a[axis], vb = b[axis], inv = 1.0f / (vb - va);
        const float low = std::min(va, vb), high = std::max(va, vb);
        for (int k = first + 1; k <= last; ++k) {
            const float pos = planes[k];
            if (!(low < pos && pos < high)) continue;
            Vec3 lo, hi;
            crossing_bounds(a, b, axis, pos, va, inv, lo, hi);
            out[k - 1].extend(lo).extend(hi);
            out[k].extend(lo).extend(hi);
        }
    }
    for (int b = first; b <= last; ++b) out[b] = intersect_boxes(out[b], box);
}

/// A box as two SIMD rows, lanes 0-2 the axes (lane 3 carries nothing): the spatial binning's
/// boxes. Its operations take BBox's minima and maxima operand for operand (simd::min and max
/// return their second operand on ties, std::min and std::max their first), so its bounds are
/// BBox's, bit for bit, even to the sign of a zero.
struct SimdBox {
    simd::Float4 lo, hi;
    static SimdBox empty() {
        return {simd::Float4(std::numeric_limits<float>::infinity()), simd::Float4(-std::numeric_limits<float>::infinity())};
    }
    static SimdBox of(const BBox& b) {
        return {simd::Float4(b.lo.x, b.lo.y, b.lo.z, 0.0f), simd::Float4(b.hi.x, b.hi.y, b.hi.z, 0.0f)};
    }
    void extend(simd::Float4 p) { lo = min(p, lo), hi = max(p, hi); }  // BBox::extend(Vec3)
    void extend(const SimdBox& b) { lo = min(b.lo, lo), hi = max(b.hi, hi); }  // BBox::extend(BBox)
    bool is_empty() const { return simd::any_greater3(lo, hi); }
    BBox to_bbox() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
};

/// chop_reference on SIMD boxes, for the spatial binning, which chops every straddling
/// reference at every plane it crosses: the same boxes bit for bit (each lane takes the scalar
/// version's operations on its axis, in the same order; the crossing's coordinate on `axis` is
/// the plane's, as there), which the tests check against chop_reference, its readable twin.
inline void chop_reference_simd(const Triangle& tri, const SimdBox& box, int axis, const float* planes, int first,
                                int last, SimdBox* out) {
    using simd::Float4;
    for (int b = first; b <= last; ++b) out[b] = SimdBox::empty();
    const Vec3 v[3] = {tri.p0, tri.p1, tri.p2};
    const Float4 p[3] = {Float4(v[0].x, v[0].y, v[0].z, 0.0f), Float4(v[1].x, v[1].y, v[1].z, 0.0f),
                         Float4(v[2].x, v[2].y, v[2].z, 0.0f)};
    for (int i = 0; i < 3; ++i) {
        // The slabs that hold the vertex, as the scalar loop's test picks them: with the planes in
        // order, those b where (b == first || x >= planes[b]) && (b == last || x <= planes[b + 1])
        // are one run of slabs, found by two scans rather than a test of every slab.
        const float x = v[i][axis];
        int b = first;
        while (b < last && !(x <= planes[b + 1])) ++b;
        if (b != first && !(x >= planes[b])) continue;  // the run is empty
        for (;;) {
            out[b].extend(p[i]);
            if (b == last || !(x >= planes[b + 1])) break;
            ++b;
        }
    }
    const Float4 on_axis = simd::lane_mask(axis);
    for (int i = 0; i < 3; ++i) {
        const int j = i == 2 ? 0 : i + 1;
        const float va = v[i][axis], vb = v[j][axis], inv = 1.0f / (vb - va);
        const float low = std::min(va, vb), high = std::max(va, vb);
        // crossing_bounds() per lane: the edge's range, the pad and whether it bounds the point.
        const Float4 a = p[i], b = p[j];
        const Float4 edge_lo = min(b, a), edge_hi = max(b, a);  // std::min(ak, bk), std::max(ak, bk)
        const Float4 pad = (abs(a) + abs(b)) * Float4(0x1p-20f) + Float4(std::numeric_limits<float>::min());
        const Float4 bounded = std::isnormal(inv) ? simd::finite(pad) : Float4(0.0f);
        const Float4 ab = b - a;
        // The planes strictly between low and high, in order: one run, as the planes are in order.
        int k = first + 1;
        while (k <= last && !(low < planes[k])) ++k;
        for (; k <= last && planes[k] < high; ++k) {
            const float pos = planes[k];
            const Float4 x = a + Float4((pos - va) * inv) * ab;
            const Float4 below = x - pad, above = x + pad;
            const Float4 lo = select(on_axis, Float4(pos), select(bounded & greater_equal(below, edge_lo), below, edge_lo));
            const Float4 hi = select(on_axis, Float4(pos), select(bounded & less_equal(above, edge_hi), above, edge_hi));
            out[k - 1].extend(lo), out[k - 1].extend(hi);
            out[k].extend(lo), out[k].extend(hi);
        }
    }
    for (int b = first; b <= last; ++b) {  // intersect_boxes(out[b], box)
        const SimdBox clipped{max(box.lo, out[b].lo), min(box.hi, out[b].hi)};
        out[b] = clipped.is_empty() ? SimdBox::empty() : clipped;
    }
}

/// Splits the reference (tri, box) at plane `axis` = pos: chop_reference at that one plane. The
/// results contain the part's points with coordinate <= pos (first) and >= pos (second); either
/// may be empty when the part lies on one side only.
inline std::pair<BBox, BBox> split_reference(const Triangle& tri, const BBox& box, int axis, float pos) {
    const float planes[3] = {pos, pos, pos};  // only planes[1] is read
    BBox sides[2];
    chop_reference(tri, box, axis, planes, 0, 1, sides);
    return {sides[0], sides[1]};
}

}  // namespace boxwood::bvh
