#pragma once
/// \file intersect_triangle.h
/// Ray-triangle tests. Both report t in units of |d| and barycentrics (u, v) with
/// p = (1-u-v)*p0 + u*p1 + v*p2, and accept a hit only for t in (tmin-closed) [tmin, tmax].
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "boxwood/core/ray.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood {

/// Which ray-triangle test a kernel uses.
enum class TriangleTest : std::uint8_t {
    watertight,       ///< Woop, Benthin, Wald 2013: no ray slips through shared edges/vertices
    moller_trumbore,  ///< Moller-Trumbore 1997: fewer operations, not watertight
};

/// Result of one ray-triangle test.
struct TriangleHit {
    float t, u, v;
};

/// Per-ray constants of the watertight test (computed once per ray): the axis permutation
/// that makes z the dominant direction axis, and the shear that maps the ray onto +z.
struct WatertightRay {
    int kx, ky, kz;
    float sx, sy, sz;
    /// The same shear in double, for the double-precision path that computes t, u, v of hits
    /// (computed once here rather than per candidate triangle: three divisions fewer each).
    double dsx, dsy, dsz;

    WatertightRay() = default;  ///< uninitialized (for arrays filled lane by lane)
    [[gnu::always_inline]] explicit WatertightRay(const Ray& ray) {
        kz = max_abs_axis(ray.dir);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        // Swap kx and ky to keep the winding when the dominant component is negative.
        if (ray.dir[kz] < 0.0f) std::swap(kx, ky);
        // The float shear is the double one rounded: a quotient of floats computed in double
        // and rounded to float is the correctly rounded float quotient (53 >= 2 * 24 + 2), so
        // this equals dir[kx] / dir[kz] in float, three divisions fewer per ray.
        set_double_shear(ray);
        sx = float(dsx);
        sy = float(dsy);
        sz = float(dsz);
    }
    /// dsx, dsy, dsz from kx, ky, kz (for callers that fill the float fields themselves).
    void set_double_shear(const Ray& ray) {
        dsx = double(ray.dir[kx]) / ray.dir[kz];
        dsy = double(ray.dir[ky]) / ray.dir[kz];
        dsz = 1.0 / double(ray.dir[kz]);
    }
};

namespace detail {

/// The largest distance, relative to the hit's own offset from the origin along an axis, by
/// which an accepted hit may lie outside its triangle's bounding box (see hit_in_triangle_box).
inline constexpr double box_tolerance = 0x1p-23;

/// Whether the point at `t` lies in the triangle's bounding box, up to box_tolerance * |t d|
/// per axis; box minus origin and t * d in double (both exact to 2^-53 relative). The float
/// inside decision is exact for the float-sheared triangle, but on slivers whose length dwarfs
/// their width by far more than 2^24 (1e8 long, 1e-33 thin: found by fuzz_ply) the shear's
/// rounding turns the sheared triangle into garbage and "hits" land millions of units away, which
/// no accelerator's box test would reach. A real hit lies in the box up to double rounding, far
/// inside the tolerance, and a ray through a shared edge meets a point of both triangles' boxes,
/// so watertightness is untouched. The slab test's margin (2 gamma(5) of t, about 6 eps left
/// after its own rounding) covers the 2 eps tolerance, so a box that contains the triangle is
/// always entered for any hit this accepts.
inline bool hit_in_triangle_box(const Ray& ray, const Triangle& tri, double t) {
    for (int a = 0; a < 3; ++a) {
        const double lo = double(std::min(std::min(tri.p0[a], tri.p1[a]), tri.p2[a])) - double(ray.org[a]);
        const double hi = double(std::max(std::max(tri.p0[a], tri.p1[a]), tri.p2[a])) - double(ray.org[a]);
        const double q = t * double(ray.dir[a]);
        const double tol = box_tolerance * std::fabs(q);
        if (!(q >= lo - tol && q <= hi + tol)) return false;
    }
    return true;
}

/// The watertight test carried out in double precision from the float inputs: used when float
/// products overflow (coordinates near 1e19 and beyond) or t cancels badly in float.
/// With inside_known, the caller has already decided in float that the ray passes inside the
/// triangle (keeping that decision identical for neighbouring triangles); only t and the
/// barycentrics are recomputed.
inline bool intersect_watertight_double(const Ray& ray, const WatertightRay& w, const Triangle& tri,
                                        float tmax, TriangleHit& hit, bool inside_known = false) {
    const double ox = ray.org[w.kx], oy = ray.org[w.ky], oz = ray.org[w.kz];
    const double sx = w.dsx, sy = w.dsy, sz = w.dsz;
    auto shear = [&](Vec3 p, double& x, double& y, double& z) {
        const double pz = double(p[w.kz]) - oz;
        x = (double(p[w.kx]) - ox) - sx * pz;
        y = (double(p[w.ky]) - oy) - sy * pz;
        z = sz * pz;
    };
    double ax, ay, az, bx, by, bz, cx, cy, cz;
    shear(tri.p0, ax, ay, az);
    shear(tri.p1, bx, by, bz);
    shear(tri.p2, cx, cy, cz);
    const double eu = cx * by - cy * bx, ev = ax * cy - ay * cx, ew = bx * ay - by * ax;
    if (!inside_known && (eu < 0.0 || ev < 0.0 || ew < 0.0) && (eu > 0.0 || ev > 0.0 || ew > 0.0))
        return false;
    const double det = eu + ev + ew;
    if (det == 0.0 || !std::isfinite(det)) return false;
    const double t = (eu * az + ev * bz + ew * cz) / det;
    // Accept on the rounded float t only: comparing the double t with tmax first would reject a
    // hit whose t rounds to exactly tmax, so a tie with a lower primitive id found later would
    // depend on the order of the tests (found by fuzz_obj: a 120000-long fan triangle).
    const float t_float = float(t);
    if (!(t_float >= ray.tmin && t_float <= tmax) || !std::isfinite(t_float)) return false;
    if (!hit_in_triangle_box(ray, tri, t)) return false;
    hit = {t_float, float(ev / det), float(ew / det)};
    return true;
}

}  // namespace detail

/// Watertight ray-triangle test (Woop, Benthin, Wald, JCGT 2013), double-sided.
/// Returns true and fills `hit` when the ray hits the triangle with t in [tmin, tmax].
/// Falls back to double precision when an edge function is exactly zero, as the paper does
/// (so both triangles sharing that edge classify the ray the same way), and when float
/// arithmetic overflows; t, u and v of a hit are always computed in double.
/// Requires compiling without FMA contraction (-ffp-contract=off): an FMA makes the edge
/// functions of a shared edge differ between its two triangles and lets rays leak through.
[[gnu::always_inline]] inline bool intersect_watertight(const Ray& ray, const WatertightRay& w,
                                                        const Triangle& tri, float tmax, TriangleHit& hit) {
    const Vec3 a = tri.p0 - ray.org, b = tri.p1 - ray.org, c = tri.p2 - ray.org;
    // Shear and scale the vertices into ray space.
    const float ax = a[w.kx] - w.sx * a[w.kz], ay = a[w.ky] - w.sy * a[w.kz];
    const float bx = b[w.kx] - w.sx * b[w.kz], by = b[w.ky] - w.sy * b[w.kz];
    const float cx = c[w.kx] - w.sx * c[w.kz], cy = c[w.ky] - w.sy * c[w.kz];
    // Scaled barycentrics (2-D edge functions).
    float eu = cx * by - cy * bx;
    float ev = ax * cy - ay * cx;
    float ew = bx * ay - by * ax;
    // The paper's fallback: on an exact zero, redo the products of the same float coordinates
    // in double (exact), so the sign is right and both triangles of an edge agree.
    if (eu == 0.0f || ev == 0.0f || ew == 0.0f) {
        eu = float(double(cx) * double(by) - double(cy) * double(bx));
        ev = float(double(ax) * double(cy) - double(ay) * double(cx));
        ew = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    // Float products overflowed (coordinates beyond ~1e19): do it all in double.
    if (!std::isfinite(eu + ev + ew)) return detail::intersect_watertight_double(ray, w, tri, tmax, hit);
    // Inside when all edge functions share a sign (either winding: double-sided).
    if ((eu < 0.0f || ev < 0.0f || ew < 0.0f) && (eu > 0.0f || ev > 0.0f || ew > 0.0f)) return false;
    if (eu + ev + ew == 0.0f) return false;
    // The inside/outside decision is made in float above (that is what keeps shared edges
    // watertight); t, u and v of an accepted hit come from double precision. In float, t loses
    // up to 1e-3 of its value on long slivers whose far vertex sits 1e5 away (the sheared
    // coordinates carry absolute errors larger than the triangle's width near the hit), which
    // is more than the slab test's margin: a BVH could then skip the box of the true closest
    // hit that brute force reports (found with fuzz_obj; tests/unit/test_triangle.cpp). Only the
    // triangles the ray's line passes through pay for it: a few per ray.
    return detail::intersect_watertight_double(ray, w, tri, tmax, hit, /*inside_known=*/true);
}

/// Moller-Trumbore ray-triangle test, double-sided, with no epsilon on the determinant
/// (slivers still hit). Not watertight: a ray through a shared edge may miss both triangles.
/// The barycentric and distance tests come before the division, on u, v and t times det with
/// det's sign folded in (as Embree's Moller-Trumbore test does), so a miss costs no division:
/// |det| in (0, inf); u' >= 0, v' >= 0 and u' + v' <= |det|; t' >= tmin x |det| (the surface a
/// secondary ray starts on, met at t near 0, usually fails here); then t = t' / det itself must
/// lie in [tmin, tmax] and be finite. (No t' <= tmax x |det| before the division: its rounding could refuse a triangle
/// whose t equals tmax, and ties at the closest hit must go to the lowest primitive id.) The
/// SIMD twins (leaf_simd4.h, packet_traverse.h) take the same steps in the same order.
[[gnu::always_inline]] inline bool intersect_moller_trumbore(const Ray& ray, const Triangle& tri,
                                                             float tmax, TriangleHit& hit) {
    const Vec3 e1 = tri.p1 - tri.p0, e2 = tri.p2 - tri.p0;
    const Vec3 pvec = cross(ray.dir, e2);
    const float det = dot(e1, pvec);
    const float abs_det = std::fabs(det);
    if (!(abs_det > 0.0f && abs_det < infinity)) return false;  // 0, inf or NaN
    // x * sign(det), exactly (a sign flip): the products with |det| below stand for u, v, t.
    const auto with_sign = [neg = std::signbit(det)](float x) { return neg ? -x : x; };
    const Vec3 tvec = ray.org - tri.p0;
    const float u_det = dot(tvec, pvec), us = with_sign(u_det);
    if (!(us >= 0.0f && us <= abs_det)) return false;
    const Vec3 qvec = cross(tvec, e1);
    const float v_det = dot(ray.dir, qvec), vs = with_sign(v_det);
    if (!(vs >= 0.0f && us + vs <= abs_det)) return false;
    const float t_det = dot(e2, qvec), ts = with_sign(t_det);
    if (!(ts >= ray.tmin * abs_det)) return false;
    const float inv_det = 1.0f / det;
    const float t = t_det * inv_det;
    if (!(t >= ray.tmin && t <= tmax) || !std::isfinite(t)) return false;  // t = inf is no hit
    hit = {t, u_det * inv_det, v_det * inv_det};
    return true;
}

/// Per-ray state for either test, so kernels can be templated on the test.
template <TriangleTest Test>
struct TriangleTester;

template <>
struct TriangleTester<TriangleTest::watertight> {
    WatertightRay w;
    explicit TriangleTester(const Ray& ray) : w(ray) {}
    bool operator()(const Ray& ray, const Triangle& tri, float tmax, TriangleHit& hit) const {
        return intersect_watertight(ray, w, tri, tmax, hit);
    }
};

template <>
struct TriangleTester<TriangleTest::moller_trumbore> {
    explicit TriangleTester(const Ray&) {}
    bool operator()(const Ray& ray, const Triangle& tri, float tmax, TriangleHit& hit) const {
        return intersect_moller_trumbore(ray, tri, tmax, hit);
    }
};

}  // namespace boxwood
