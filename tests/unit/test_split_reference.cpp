// split_reference and chop_reference (the sbvh's clips of a triangle reference at planes) must
// be conservative: every point of the triangle on a side of a plane (in a slab between planes),
// inside the reference's box, lies in that side's (slab's) box. Checked with points computed in
// long double (64-bit mantissa, far finer than the float boxes) on random, sliver, huge, tiny and
// subnormal triangles, on chains of splits, and on chops as the builder's spatial binning makes
// them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "builders/split_reference.h"

namespace boxwood::bvh {
namespace {

using Point = std::array<long double, 3>;

bool inside(const BBox& b, const Point& p) {
    for (int a = 0; a < 3; ++a)
        if (p[a] < (long double)b.lo[a] || p[a] > (long double)b.hi[a]) return false;
    return true;
}

/// Points of the triangle: vertices, the exact crossings of its edges with `pos` on `axis`,
/// and interior points from fixed and random barycentrics.
std::vector<Point> sample(const Triangle& t, int axis, float pos, std::mt19937& rng) {
    const Vec3 v[3] = {t.p0, t.p1, t.p2};
    std::vector<Point> out;
    for (const Vec3& p : v) out.push_back({p.x, p.y, p.z});
    for (int i = 0; i < 3; ++i) {
        const Vec3& a = v[i];
        const Vec3& b = v[(i + 1) % 3];
        const long double va = a[axis], vb = b[axis];
        if ((va < pos && vb > pos) || (va > pos && vb < pos)) {
            const long double s = ((long double)pos - va) / (vb - va);
            Point p;
            for (int k = 0; k < 3; ++k) p[k] = (long double)a[k] + s * ((long double)b[k] - a[k]);
            p[axis] = pos;  // the crossing lies on the plane (s rounds; the plane is exact)
            out.push_back(p);
        }
    }
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 20; ++i) {
        long double x = u(rng), y = u(rng);
        if (x + y > 1) x = 1 - x, y = 1 - y;
        Point p;
        for (int k = 0; k < 3; ++k) p[k] = (1 - x - y) * t.p0[k] + x * t.p1[k] + y * t.p2[k];
        out.push_back(p);
    }
    return out;
}

/// Checks one split of (tri, box) against the sampled points; returns how many were checked.
int check_split(const Triangle& tri, const BBox& box, int axis, float pos, std::mt19937& rng) {
    const auto [left, right] = split_reference(tri, box, axis, pos);
    if (!left.is_empty()) {
        EXPECT_TRUE(box.contains(left));
        EXPECT_LE(left.hi[axis], pos);
    }
    if (!right.is_empty()) {
        EXPECT_TRUE(box.contains(right));
        EXPECT_GE(right.lo[axis], pos);
    }
    int checked = 0;
    for (const Point& p : sample(tri, axis, pos, rng)) {
        if (!inside(box, p)) continue;  // not part of this reference
        if (p[axis] <= pos) {
            ++checked;
            EXPECT_TRUE(inside(left, p)) << "left side loses (" << double(p[0]) << "," << double(p[1]) << ","
                                         << double(p[2]) << ") at axis " << axis << " pos " << pos;
        }
        if (p[axis] >= pos) {
            ++checked;
            EXPECT_TRUE(inside(right, p)) << "right side loses (" << double(p[0]) << "," << double(p[1]) << ","
                                          << double(p[2]) << ") at axis " << axis << " pos " << pos;
        }
    }
    return checked;
}

std::vector<Triangle> triangles(std::mt19937& rng) {
    std::vector<Triangle> out;
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    auto vec = [&](float scale, Vec3 offset) { return Vec3{u(rng), u(rng), u(rng)} * scale + offset; };
    for (int i = 0; i < 300; ++i) out.push_back({vec(1, {}), vec(1, {}), vec(1, {})});
    for (int i = 0; i < 100; ++i) {  // long slivers
        const Vec3 a = vec(100, {}), d = vec(1e-3f, {});
        out.push_back({a, -a, -a + d});
    }
    for (int i = 0; i < 100; ++i) out.push_back({vec(1e30f, {}), vec(1e30f, {}), vec(1e30f, {})});  // huge
    for (int i = 0; i < 100; ++i) out.push_back({vec(1e-30f, {}), vec(1e-30f, {}), vec(1e-30f, {})});  // tiny
    for (int i = 0; i < 100; ++i) {  // far from the origin, small: few float steps across
        const Vec3 o{1e5f, -3e5f, 7e4f};
        out.push_back({vec(0.05f, o), vec(0.05f, o), vec(0.05f, o)});
    }
    return out;
}

TEST(SplitReference, ConservativeAtRandomPlanes) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    long checked = 0;
    for (const Triangle& tri : triangles(rng)) {
        if (is_degenerate(tri)) continue;
        const BBox box = tri.bounds();
        for (int axis = 0; axis < 3; ++axis) {
            for (int k = 0; k < 5; ++k) {
                const float pos = box.lo[axis] + u(rng) * (box.hi[axis] - box.lo[axis]);
                checked += check_split(tri, box, axis, pos, rng);
            }
            // Planes through the vertices: a side may be a single point or an edge.
            for (const Vec3& p : {tri.p0, tri.p1, tri.p2}) checked += check_split(tri, box, axis, p[axis], rng);
        }
    }
    EXPECT_GT(checked, 100000);
}

TEST(SplitReference, ChainsOfSplitsCoverTheTriangle) {
    // Split at consecutive planes, each time splitting the rest: references clipped again and
    // again, as a deep node's partition_spatial meets them (and as the binning chopped before
    // chop_reference).
    std::mt19937 rng(12);
    long checked = 0;
    for (const Triangle& tri : triangles(rng)) {
        if (is_degenerate(tri)) continue;
        const BBox box = tri.bounds();
        for (int axis = 0; axis < 3; ++axis) {
            BBox rest = box;
            const int bins = 16;
            for (int b = 1; b < bins && !rest.is_empty(); ++b) {
                const float pos = float(double(box.lo[axis]) + (double(box.hi[axis]) - box.lo[axis]) * b / bins);
                if (!(pos > rest.lo[axis])) continue;
                checked += check_split(tri, rest, axis, pos, rng);
                rest = split_reference(tri, rest, axis, pos).second;
            }
        }
    }
    EXPECT_GT(checked, 100000);
}

TEST(SplitReference, ChoppedPiecesCoverTheirSlabs) {
    // chop_reference, as the spatial binning calls it: 16 planes over a box wider than the
    // reference's, the reference's own bins from the planes, and every sampled point of the
    // triangle inside the reference's box found in the piece of each slab that holds it.
    std::mt19937 rng(14);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    long checked = 0;
    for (const Triangle& tri : triangles(rng)) {
        if (is_degenerate(tri)) continue;
        const BBox tri_box = tri.bounds();
        for (int axis = 0; axis < 3; ++axis) {
            const double lo = tri_box.lo[axis], hi = tri_box.hi[axis], extent = hi - lo;
            if (!(extent > 0)) continue;
            // The reference's box: the triangle's, cut down on the axis (as a clipped reference's is).
            BBox box = tri_box;
            box.lo[axis] = float(lo + extent * 0.3 * u(rng));
            box.hi[axis] = float(hi - extent * 0.3 * u(rng));
            const int bins = 16;
            float planes[bins + 1];
            const double node_lo = lo - extent * 0.2, node_extent = extent * 1.4;
            for (int b = 0; b <= bins; ++b) planes[b] = float(node_lo + node_extent * b / bins);
            auto bin_of = [&](float x) {
                int b = 0;
                while (b + 1 < bins && x >= planes[b + 1]) ++b;
                return b;
            };
            const int first = bin_of(box.lo[axis]), last = bin_of(box.hi[axis]);
            BBox pieces[bins];
            chop_reference(tri, box, axis, planes, first, last, pieces);
            std::vector<Point> points;  // the vertices, the crossings of every plane, interior points
            for (int k = first + 1; k <= last; ++k)
                for (const Point& p : sample(tri, axis, planes[k], rng)) points.push_back(p);
            if (first == last) points = sample(tri, axis, planes[first], rng);
            for (const Point& p : points) {
                if (!inside(box, p)) continue;
                for (int b = first; b <= last; ++b) {
                    const bool in_slab = (b == first || p[axis] >= planes[b]) && (b == last || p[axis] <= planes[b + 1]);
                    if (!in_slab) continue;
                    ++checked;
                    EXPECT_TRUE(inside(pieces[b], p)) << "slab " << b << " of " << first << ".." << last << " loses ("
                                                      << double(p[0]) << "," << double(p[1]) << "," << double(p[2])
                                                      << ") on axis " << axis;
                }
            }
            for (int b = first; b <= last; ++b) {
                if (pieces[b].is_empty()) continue;
                EXPECT_TRUE(box.contains(pieces[b]));
                if (b > first) {
                    EXPECT_GE(pieces[b].lo[axis], planes[b]);
                }
                if (b < last) {
                    EXPECT_LE(pieces[b].hi[axis], planes[b + 1]);
                }
            }
        }
    }
    EXPECT_GT(checked, 20000);
}

/// The same float bits (so +0 and -0 differ, and NaNs compare by their bits).
bool same_bits(const BBox& a, const BBox& b) { return std::memcmp(&a, &b, sizeof(BBox)) == 0; }

TEST(SplitReference, SimdChopIsTheScalarChopBitForBit) {
    // chop_reference_simd, the spatial binning's fast twin, against chop_reference: the same boxes
    // to the bit for every slab, on every kind of triangle above plus ones at the ends of the float
    // range and with zeros of both signs, with planes over the box (as the binning places them),
    // planes through the vertices, and references already cut down on the axis.
    std::mt19937 rng(15);
    std::uniform_real_distribution<float> u(0.0f, 1.0f), v(-1.0f, 1.0f);
    std::vector<Triangle> tris = triangles(rng);
    const float big = 0.9f * std::numeric_limits<float>::max(), sub = 1e-40f;
    for (int i = 0; i < 200; ++i) {
        const float scale = i % 3 == 0 ? big : i % 3 == 1 ? sub : 1.0f;
        auto vec = [&] { return Vec3{v(rng) * scale, v(rng) * scale, i % 5 == 0 ? -0.0f : v(rng) * scale}; };
        tris.push_back({vec(), vec(), vec()});
    }
    // Zeros of both signs at the low ends of the boxes and, mirrored, at the high ends.
    tris.push_back({{0.0f, -0.0f, 1.0f}, {-0.0f, 1.0f, 0.0f}, {1.0f, 0.0f, -0.0f}});
    tris.push_back({{-0.0f, 0.0f, -1.0f}, {0.0f, -1.0f, -0.0f}, {-1.0f, -0.0f, 0.0f}});
    long compared = 0, nonempty = 0;
    for (const Triangle& tri : tris) {
        const BBox tri_box = tri.bounds();
        for (int axis = 0; axis < 3; ++axis) {
            const double lo = tri_box.lo[axis], hi = tri_box.hi[axis], extent = hi - lo;
            if (!(extent > 0)) continue;
            for (int variant = 0; variant < 3; ++variant) {
                BBox box = tri_box;
                if (variant == 1) {  // a clipped reference's box
                    box.lo[axis] = float(lo + extent * 0.3 * u(rng));
                    box.hi[axis] = float(hi - extent * 0.3 * u(rng));
                }
                const int bins = 16;
                float planes[bins + 1];
                const double node_lo = variant == 2 ? lo : lo - extent * 0.2 * u(rng);
                const double node_extent = variant == 2 ? extent : (hi - node_lo) * (1 + 0.2 * u(rng));
                for (int b = 0; b <= bins; ++b) planes[b] = float(node_lo + node_extent * b / bins);
                if (variant == 2) planes[1 + int(u(rng) * 14)] = tri.p1[axis];  // a plane through a vertex
                std::sort(planes, planes + bins + 1);
                for (int first = 0; first < bins; first += 1 + int(u(rng) * 4)) {
                    const int last = std::min(bins - 1, first + int(u(rng) * 6));
                    BBox scalar[bins];
                    SimdBox simd[bins];
                    chop_reference(tri, box, axis, planes, first, last, scalar);
                    chop_reference_simd(tri, SimdBox::of(box), axis, planes, first, last, simd);
                    for (int b = first; b <= last; ++b) {
                        ++compared;
                        nonempty += !scalar[b].is_empty();
                        EXPECT_TRUE(same_bits(simd[b].to_bbox(), scalar[b]))
                            << "slab " << b << " of " << first << ".." << last << " on axis " << axis;
                    }
                }
            }
        }
    }
    EXPECT_GT(compared, 50000);
    EXPECT_GT(nonempty, 20000);
}

TEST(SplitReference, ConservativeAtTheEndsOfTheFloatRange) {
    // Coordinates near FLT_MAX (where a + s (b - a) would overflow, so the edge's range is
    // used), subnormal ones (all three: edges too short for a normal reciprocal, so the edge's
    // range again), both mixed, and triangles with one axis of ordinary size and two subnormal
    // ones: cut across the ordinary axis, their crossings' subnormal coordinates need the pad's
    // FLT_MIN.
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const float big = 0.9f * std::numeric_limits<float>::max(), sub = 1e-40f;
    long checked = 0;
    for (int i = 0; i < 400; ++i) {
        const float sa = i % 4 == 0 ? big : i % 4 == 1 ? sub : big, sb = i % 4 == 2 ? sub : sa;
        auto vec = [&](float scale) {
            if (i % 4 == 3) return Vec3{u(rng), u(rng) * sub, u(rng) * sub};
            return Vec3{u(rng) * scale, u(rng) * scale, u(rng) * scale};
        };
        const Triangle tri{vec(sa), vec(sb), vec(sa)};
        const BBox box = tri.bounds();
        for (int axis = 0; axis < 3; ++axis) {
            if (!(box.hi[axis] > box.lo[axis])) continue;
            for (int k = 0; k < 4; ++k) {
                const double t = 0.5 + 0.5 * double(u(rng));  // in double: hi - lo overflows float
                const float pos = float(double(box.lo[axis]) + t * (double(box.hi[axis]) - double(box.lo[axis])));
                checked += check_split(tri, box, axis, pos, rng);
            }
        }
    }
    EXPECT_GT(checked, 10000);
}

TEST(SplitReference, CrossingsAreTight) {
    // Conservative is not enough: a crossing's box on the other axes spans only a few float steps
    // of the edge's magnitude (the pad), not the whole edge. A long diagonal edge crossing x = 0.
    const Triangle tri{{-100, -100, -100}, {100, 100, 100}, {-100, 100, -100}};
    const BBox box = tri.bounds();
    const auto [left, right] = split_reference(tri, box, 0, 0.0f);
    // The left side: vertices p0 and p2 (x = -100) and the crossings of edges p0p1 (at y = z = 0)
    // and p1p2 (at y = 100, z = 0): its box reaches z = 0 and no further than 1e-3 past it.
    EXPECT_GE(left.hi[2], 0.0f);
    EXPECT_LT(left.hi[2], 1e-3f);
    EXPECT_GE(right.hi[2], 100.0f);
    EXPECT_LE(right.lo[2], 0.0f);
    EXPECT_GT(right.lo[2], -1e-3f);
    EXPECT_LE(right.lo[1], 0.0f);
    EXPECT_GT(right.lo[1], -1e-3f);
}

TEST(SplitReference, OneSideOnly) {
    const Triangle tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    // The reference's box holds only the part with x >= 0.5: its left part at x = 0.25 is empty.
    const BBox box{{0.5f, 0, 0}, {1, 0.5f, 0}};
    const auto [left, right] = split_reference(tri, box, 0, 0.25f);
    EXPECT_TRUE(left.is_empty());
    EXPECT_TRUE(right.lo == box.lo && right.hi == box.hi);
}

}  // namespace
}  // namespace boxwood::bvh
