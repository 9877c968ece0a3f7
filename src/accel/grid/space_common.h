#pragma once
/// \file space_common.h
/// Pieces the space-subdivision structures (uniform grid, octree) share: the kept triangles,
/// conservative cell bounds, the double-precision slab test, the stop rule and the cell's
/// triangle loop. See docs/accel.md ("Space subdivision: why the answers stay exact").
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "../closest_hit.h"
#include "boxwood/accel/accel.h"

namespace boxwood::space {

/// Relative slack on t used by the stop and cull rules: a cell is skipped only when it starts
/// beyond best_t * (1 + t_slack). It covers the rounding of a triangle test's t (the watertight
/// test keeps at least ~12 good bits before it falls back to double), so a triangle whose
/// reported t ties or beats the closest hit is never left in an unvisited cell.
inline constexpr double t_slack = 0x1p-10;

/// The far end of the t range a later cell must start before to be worth visiting.
inline double cull_limit(float best_t) {
    const double b = best_t;
    return b + std::fabs(b) * t_slack;
}

/// The same slack at the start of the ray: cells are visited from tmin * (1 -+ t_slack) on, so a
/// triangle whose reported t is just above tmin is not lost in a cell left just before it.
inline double start_limit(float tmin) {
    const double b = tmin;
    return b - std::fabs(b) * t_slack;
}

/// Box in double precision.
struct DBox {
    double lo[3], hi[3];
};

/// Non-degenerate triangles in scene order and their primitive ids (increasing).
struct KeptTriangles {
    std::vector<Triangle> triangles;
    std::vector<std::uint32_t> prim_ids;
    std::uint64_t degenerate = 0;
};

inline KeptTriangles keep_non_degenerate(std::span<const Triangle> triangles) {
    KeptTriangles k;
    k.triangles.reserve(triangles.size());
    k.prim_ids.reserve(triangles.size());
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        if (is_degenerate(triangles[i])) continue;
        k.triangles.push_back(triangles[i]);
        k.prim_ids.push_back(std::uint32_t(i));
    }
    k.degenerate = triangles.size() - k.triangles.size();
    return k;
}

/// The margin every triangle box is grown by before it is assigned to cells: 2^-22 of the
/// largest coordinate magnitude or extent of the scene (4 float ulps of the largest coordinate).
/// It swamps the double-precision rounding of cell indices and slab distances, and the float
/// rounding of where a triangle test says a ray crosses a triangle, so a triangle is in every
/// cell a ray can be in when the test reports a hit. (Rounding along the ray is covered by
/// t_slack instead.)
inline double cell_margin(const BBox& scene) {
    double m = 0.0;
    for (int a = 0; a < 3; ++a) {
        m = std::max({m, std::fabs(double(scene.lo[a])), std::fabs(double(scene.hi[a])),
                      double(scene.hi[a]) - double(scene.lo[a])});
    }
    return m * 0x1p-22 + 1e-30;
}

/// Triangle boxes grown by `margin`, in double.
inline std::vector<DBox> grown_boxes(const std::vector<Triangle>& tris, double margin) {
    std::vector<DBox> boxes(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
        const BBox b = tris[i].bounds();
        for (int a = 0; a < 3; ++a) {
            boxes[i].lo[a] = double(b.lo[a]) - margin;
            boxes[i].hi[a] = double(b.hi[a]) + margin;
        }
    }
    return boxes;
}

/// The union of `boxes`, grown once more by `margin` (so every triangle lies strictly inside).
inline DBox union_box(const std::vector<DBox>& boxes, double margin) {
    DBox u{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
    for (const DBox& b : boxes) {
        for (int a = 0; a < 3; ++a) {
            u.lo[a] = std::min(u.lo[a], b.lo[a]);
            u.hi[a] = std::max(u.hi[a], b.hi[a]);
        }
    }
    for (int a = 0; a < 3; ++a) {
        u.lo[a] -= margin;
        u.hi[a] += margin;
    }
    return u;
}

/// Separating-axis test (Akenine-Moller 2001) of a triangle against the box lo..hi grown by
/// `margin` on every side, in double: true unless an axis separates them. Used after the bounding
/// boxes overlap, so only the triangle normal and the nine edge-cross axes are tried. With the
/// margin it is conservative: it accepts every cell within `margin` (per axis) of the triangle.
inline bool triangle_overlaps_box(const Triangle& tri, const double lo[3], const double hi[3], double margin) {
    double c[3], h[3], v[3][3];
    for (int a = 0; a < 3; ++a) {
        c[a] = 0.5 * (lo[a] + hi[a]);
        h[a] = 0.5 * (hi[a] - lo[a]) + margin;
        v[0][a] = double(tri.p0[a]) - c[a];
        v[1][a] = double(tri.p1[a]) - c[a];
        v[2][a] = double(tri.p2[a]) - c[a];
    }
    double e[3][3];
    for (int a = 0; a < 3; ++a) {
        e[0][a] = v[1][a] - v[0][a];
        e[1][a] = v[2][a] - v[1][a];
        e[2][a] = v[0][a] - v[2][a];
    }
    // Nine axes: unit axis i x edge j. Project the triangle and the box onto each.
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
            const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
            // axis = e_i x edge = (0.. with components on i1, i2): (-edge[i2] on i1, edge[i1] on i2)
            const double ax1 = -e[j][i2], ax2 = e[j][i1];
            double pmin = INFINITY, pmax = -INFINITY;
            for (int k = 0; k < 3; ++k) {
                const double p = ax1 * v[k][i1] + ax2 * v[k][i2];
                pmin = std::min(pmin, p);
                pmax = std::max(pmax, p);
            }
            const double r = h[i1] * std::fabs(ax1) + h[i2] * std::fabs(ax2);
            // Relative slack for the rounding of these products (far below the margin's effect).
            const double slack = 1e-12 * (std::fabs(pmin) + std::fabs(pmax) + r);
            if (pmin > r + slack || pmax < -r - slack) return false;
        }
    }
    // The triangle's plane.
    const double n[3] = {e[0][1] * e[1][2] - e[0][2] * e[1][1], e[0][2] * e[1][0] - e[0][0] * e[1][2],
                         e[0][0] * e[1][1] - e[0][1] * e[1][0]};
    const double d = n[0] * v[0][0] + n[1] * v[0][1] + n[2] * v[0][2];
    const double r = h[0] * std::fabs(n[0]) + h[1] * std::fabs(n[1]) + h[2] * std::fabs(n[2]);
    const double slack = 1e-12 * (std::fabs(d) + r);
    return std::fabs(d) <= r + slack;
}

inline double surface_area(const DBox& b) {
    const double dx = b.hi[0] - b.lo[0], dy = b.hi[1] - b.lo[1], dz = b.hi[2] - b.lo[2];
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

/// Per-ray constants in double.
struct DRay {
    double org[3];
    double inv_dir[3];  ///< +-inf for a zero component (the sign of the zero kept)
    explicit DRay(const Ray& r) {
        for (int a = 0; a < 3; ++a) {
            org[a] = r.org[a];
            inv_dir[a] = 1.0 / double(r.dir[a]);
        }
    }
};

/// Slab test of a box against [t0, t1] in double. A NaN from 0 * inf (an axis-parallel ray
/// whose origin lies on a slab plane) is ignored by the comparisons: inside that slab.
inline bool slab(const DRay& r, const double lo[3], const double hi[3], double& t0, double& t1) {
    for (int a = 0; a < 3; ++a) {
        double tn = (lo[a] - r.org[a]) * r.inv_dir[a];
        double tf = (hi[a] - r.org[a]) * r.inv_dir[a];
        if (std::signbit(r.inv_dir[a])) std::swap(tn, tf);
        t0 = tn > t0 ? tn : t0;
        t1 = tf < t1 ? tf : t1;
    }
    return t0 <= t1;
}

/// The last few triangles a ray tested (mailboxing): a triangle referenced by several cells
/// along the ray is tested once. Skipping a repeat is exact: the test is deterministic, so a
/// second test could only give the same answer.
struct Mailbox {
    static constexpr int size = 8;
    std::uint32_t ids[size] = {~0u, ~0u, ~0u, ~0u, ~0u, ~0u, ~0u, ~0u};
    unsigned next = 0;
    /// True if `k` was seen; otherwise remembers it.
    bool seen(std::uint32_t k) {
        bool found = false;
        for (int i = 0; i < size; ++i) found |= ids[i] == k;
        if (!found) ids[next++ % size] = k;
        return found;
    }
};

/// Tests the triangles `refs` index; keeps the closest hit (lowest primitive id on exact ties,
/// as brute force does). With AnyHit returns true at the first hit.
template <TriangleTest Test, bool AnyHit, bool Count>
[[gnu::always_inline]] inline bool test_cell(const std::uint32_t* refs, std::uint32_t count, const Triangle* tris,
                                             const std::uint32_t* prim_ids, const Ray& ray,
                                             const TriangleTester<Test>& tester, float& best_t, Hit& hit,
                                             Mailbox& mailbox, TraversalCounters* counters) {
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint32_t k = refs[i];
        if (mailbox.seen(k)) continue;
        if constexpr (Count) counters->triangles_tested++;
        TriangleHit h;
        if (tester(ray, tris[k], best_t, h)) {
            if constexpr (AnyHit) return true;
            keep_closest(h, prim_ids[k], best_t, hit);
        }
    }
    return false;
}

}  // namespace boxwood::space
