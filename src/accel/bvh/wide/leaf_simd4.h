#pragma once
/// \file leaf_simd4.h
/// The watertight triangle test (intersect_watertight in intersect_triangle.h) on the four
/// lanes of a TriBlock4: per lane the same IEEE operations in the same order as the scalar
/// inside/outside test (SSE mul/sub/add never fuse: the build has -ffp-contract=off), so the lanes it rejects are exactly the
/// ones the scalar test rejects. Lanes the ray's line passes through go on, four at a time, to
/// the double-precision part of the scalar test (detail::intersect_watertight_double with
/// inside_known), carried out in AVX doubles with the same operations in the same order, so t,
/// u and v are bit-identical to it. Lanes with an edge function exactly 0 or a sum that is not
/// finite go to the scalar test itself. Hits are folded in with keep_closest (t <= closest so
/// far; ties to the lowest prim), whose result does not depend on the order of the lanes.
/// Also the 4-lane Moller-Trumbore test (leaf_moller4), and leaf_simd4(), which picks the one
/// of the ray's triangle test. Include after defining BOXWOOD_WIDE_TARGET (an ISA with AVX at least).
#include <immintrin.h>

#include "../../closest_hit.h"
#include "boxwood/accel/bvh/wide_bvh.h"
#include "boxwood/geometry/intersect_triangle.h"

namespace boxwood::bvh {
namespace {

/// Per-ray constants of the 4-lane test: the origin and shear in the permuted axes.
struct WatertightRay4 {
    __m128 org[3];  ///< org[kx], org[ky], org[kz]
    __m128 sx, sy, sz, tmin;
    __m256d dorg[3];         ///< the origin in double, permuted as org
    __m256d dsx, dsy, dsz;   ///< WatertightRay's double shear
    __m256d axis_org[3], axis_dir[3];  ///< origin and direction in double, unpermuted (box check)
    int kx, ky, kz;
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET WatertightRay4(const Ray& ray, const WatertightRay& w)
        : sx(_mm_set1_ps(w.sx)), sy(_mm_set1_ps(w.sy)), sz(_mm_set1_ps(w.sz)), tmin(_mm_set1_ps(ray.tmin)),
          dsx(_mm256_set1_pd(w.dsx)), dsy(_mm256_set1_pd(w.dsy)), dsz(_mm256_set1_pd(w.dsz)),
          kx(w.kx), ky(w.ky), kz(w.kz) {
        org[0] = _mm_set1_ps(ray.org[kx]);
        org[1] = _mm_set1_ps(ray.org[ky]);
        org[2] = _mm_set1_ps(ray.org[kz]);
        for (int i = 0; i < 3; ++i) {
            dorg[i] = _mm256_cvtps_pd(org[i]);
            axis_org[i] = _mm256_set1_pd(double(ray.org[i]));
            axis_dir[i] = _mm256_set1_pd(double(ray.dir[i]));
        }
    }
};

/// One vertex of the four lanes of `b` sheared into ray space in double, as
/// detail::intersect_watertight_double does. (A function, not a lambda: a lambda would not get
/// the target attribute and would not compile in a portable build.)
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline void shear_double4(const TriBlock4& b, int vertex,
                                                                    const WatertightRay4& r, __m256d& x, __m256d& y,
                                                                    __m256d& z) {
    const __m256d px = _mm256_cvtps_pd(_mm_load_ps(b.p[3 * vertex + r.kx]));
    const __m256d py = _mm256_cvtps_pd(_mm_load_ps(b.p[3 * vertex + r.ky]));
    const __m256d pz = _mm256_sub_pd(_mm256_cvtps_pd(_mm_load_ps(b.p[3 * vertex + r.kz])), r.dorg[2]);
    x = _mm256_sub_pd(_mm256_sub_pd(px, r.dorg[0]), _mm256_mul_pd(r.dsx, pz));
    y = _mm256_sub_pd(_mm256_sub_pd(py, r.dorg[1]), _mm256_mul_pd(r.dsy, pz));
    z = _mm256_mul_pd(r.dsz, pz);
}

/// detail::intersect_watertight_double(inside_known = true) on the four lanes of `b`: the
/// lanes (of `lanes`) whose t rounds into [tmin, tmax] and is finite, with t, u, v per lane.
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline unsigned watertight_double4(const TriBlock4& b, unsigned lanes,
                                                                             const WatertightRay4& r, float tmax,
                                                                             float* t, float* u, float* v) {
    __m256d ax, ay, az, bx, by, bz, cx, cy, cz;
    shear_double4(b, 0, r, ax, ay, az);
    shear_double4(b, 1, r, bx, by, bz);
    shear_double4(b, 2, r, cx, cy, cz);
    const __m256d eu = _mm256_sub_pd(_mm256_mul_pd(cx, by), _mm256_mul_pd(cy, bx));
    const __m256d ev = _mm256_sub_pd(_mm256_mul_pd(ax, cy), _mm256_mul_pd(ay, cx));
    const __m256d ew = _mm256_sub_pd(_mm256_mul_pd(bx, ay), _mm256_mul_pd(by, ax));
    const __m256d det = _mm256_add_pd(_mm256_add_pd(eu, ev), ew);
    const __m256d num =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(eu, az), _mm256_mul_pd(ev, bz)), _mm256_mul_pd(ew, cz));
    const __m256d td = _mm256_div_pd(num, det);
    const __m128 tf = _mm256_cvtpd_ps(td);
    const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    const __m256d det_ok = _mm256_and_pd(_mm256_cmp_pd(det, _mm256_setzero_pd(), _CMP_NEQ_OQ),
                                         _mm256_cmp_pd(_mm256_and_pd(det, abs_mask), _mm256_set1_pd(infinity),
                                                       _CMP_LT_OQ));
    const __m128 t_ok = _mm_and_ps(
        _mm_and_ps(_mm_cmp_ps(tf, r.tmin, _CMP_GE_OQ), _mm_cmp_ps(tf, _mm_set1_ps(tmax), _CMP_LE_OQ)),
        _mm_cmp_ps(_mm_andnot_ps(_mm_set1_ps(-0.0f), tf), _mm_set1_ps(infinity), _CMP_LT_OQ));
    unsigned ok = lanes & unsigned(_mm256_movemask_pd(det_ok)) & unsigned(_mm_movemask_ps(t_ok));
    if (ok == 0) return 0;
    // detail::hit_in_triangle_box, the same operations per lane.
    const __m256d tol_scale = _mm256_set1_pd(detail::box_tolerance);
    for (int a = 0; a < 3; ++a) {
        const __m128 p0 = _mm_load_ps(b.p[a]), p1 = _mm_load_ps(b.p[3 + a]), p2 = _mm_load_ps(b.p[6 + a]);
        const __m256d lo = _mm256_sub_pd(_mm256_cvtps_pd(_mm_min_ps(_mm_min_ps(p0, p1), p2)), r.axis_org[a]);
        const __m256d hi = _mm256_sub_pd(_mm256_cvtps_pd(_mm_max_ps(_mm_max_ps(p0, p1), p2)), r.axis_org[a]);
        const __m256d q = _mm256_mul_pd(td, r.axis_dir[a]);
        const __m256d tol = _mm256_mul_pd(tol_scale, _mm256_and_pd(q, abs_mask));
        const __m256d inside = _mm256_and_pd(_mm256_cmp_pd(q, _mm256_sub_pd(lo, tol), _CMP_GE_OQ),
                                             _mm256_cmp_pd(q, _mm256_add_pd(hi, tol), _CMP_LE_OQ));
        ok &= unsigned(_mm256_movemask_pd(inside));
    }
    if (ok == 0) return 0;
    _mm_store_ps(t, tf);
    _mm_store_ps(u, _mm256_cvtpd_ps(_mm256_div_pd(ev, det)));
    _mm_store_ps(v, _mm256_cvtpd_ps(_mm256_div_pd(ew, det)));
    return ok;
}

/// Tests the `count` triangles of a leaf stored in blocks[0 .. ceil(count / 4)).
template <bool AnyHit>
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline bool leaf_watertight4(const TriBlock4* blocks, std::uint32_t count,
                                                                       const Ray& ray, const WatertightRay& w,
                                                                       const WatertightRay4& r, float& best_t,
                                                                       Hit& hit) {
    const __m128 zero = _mm_setzero_ps();
    const __m128 sign = _mm_set1_ps(-0.0f);
    const __m128 inf = _mm_set1_ps(infinity);
    for (std::uint32_t base = 0; base < count; base += 4) {
        const TriBlock4& b = blocks[base / 4];
        const unsigned valid = count - base >= 4 ? 0xFu : (1u << (count - base)) - 1u;
        // a = p0 - org (then b, c), in the permuted axes kx, ky, kz.
        const __m128 a_x = _mm_sub_ps(_mm_load_ps(b.p[0 + r.kx]), r.org[0]);
        const __m128 a_y = _mm_sub_ps(_mm_load_ps(b.p[0 + r.ky]), r.org[1]);
        const __m128 a_z = _mm_sub_ps(_mm_load_ps(b.p[0 + r.kz]), r.org[2]);
        const __m128 b_x = _mm_sub_ps(_mm_load_ps(b.p[3 + r.kx]), r.org[0]);
        const __m128 b_y = _mm_sub_ps(_mm_load_ps(b.p[3 + r.ky]), r.org[1]);
        const __m128 b_z = _mm_sub_ps(_mm_load_ps(b.p[3 + r.kz]), r.org[2]);
        const __m128 c_x = _mm_sub_ps(_mm_load_ps(b.p[6 + r.kx]), r.org[0]);
        const __m128 c_y = _mm_sub_ps(_mm_load_ps(b.p[6 + r.ky]), r.org[1]);
        const __m128 c_z = _mm_sub_ps(_mm_load_ps(b.p[6 + r.kz]), r.org[2]);
        const __m128 ax = _mm_sub_ps(a_x, _mm_mul_ps(r.sx, a_z)), ay = _mm_sub_ps(a_y, _mm_mul_ps(r.sy, a_z));
        const __m128 bx = _mm_sub_ps(b_x, _mm_mul_ps(r.sx, b_z)), by = _mm_sub_ps(b_y, _mm_mul_ps(r.sy, b_z));
        const __m128 cx = _mm_sub_ps(c_x, _mm_mul_ps(r.sx, c_z)), cy = _mm_sub_ps(c_y, _mm_mul_ps(r.sy, c_z));
        const __m128 eu = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
        const __m128 ev = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
        const __m128 ew = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
        const __m128 det = _mm_add_ps(_mm_add_ps(eu, ev), ew);
        // Lanes for the scalar test: an exact zero edge function, or a non-finite sum.
        const __m128 any_zero =
            _mm_or_ps(_mm_or_ps(_mm_cmp_ps(eu, zero, _CMP_EQ_OQ), _mm_cmp_ps(ev, zero, _CMP_EQ_OQ)),
                      _mm_cmp_ps(ew, zero, _CMP_EQ_OQ));
        const __m128 finite = _mm_cmp_ps(_mm_andnot_ps(sign, det), inf, _CMP_LT_OQ);
        const __m128 to_scalar = _mm_or_ps(any_zero, _mm_andnot_ps(finite, _mm_castsi128_ps(_mm_set1_epi32(-1))));
        const __m128 neg = _mm_or_ps(_mm_or_ps(_mm_cmp_ps(eu, zero, _CMP_LT_OQ), _mm_cmp_ps(ev, zero, _CMP_LT_OQ)),
                                     _mm_cmp_ps(ew, zero, _CMP_LT_OQ));
        const __m128 pos = _mm_or_ps(_mm_or_ps(_mm_cmp_ps(eu, zero, _CMP_GT_OQ), _mm_cmp_ps(ev, zero, _CMP_GT_OQ)),
                                     _mm_cmp_ps(ew, zero, _CMP_GT_OQ));
        // Inside (all edge functions of one sign) and det != 0.
        const __m128 inside = _mm_andnot_ps(_mm_and_ps(neg, pos), _mm_cmp_ps(det, zero, _CMP_NEQ_OQ));
        const unsigned m_inside = unsigned(_mm_movemask_ps(inside));
        const unsigned m_scalar_edges = unsigned(_mm_movemask_ps(to_scalar)) & valid;
        if (((m_inside & valid) | m_scalar_edges) == 0) continue;
        // The lanes the ray passes through get t, u, v in double, four at once; the SIMD part
        // above has rejected the misses, which are most. Fallback lanes take the scalar test.
        const unsigned m_double = valid & m_inside & ~m_scalar_edges;
        if (m_double != 0) {
            alignas(16) float t[4], u[4], v[4];
            for (unsigned m = watertight_double4(b, m_double, r, best_t, t, u, v); m != 0; m &= m - 1) {
                const int lane = __builtin_ctz(m);
                if constexpr (AnyHit) return true;
                if (t[lane] <= best_t) keep_closest(TriangleHit{t[lane], u[lane], v[lane]}, b.prim[lane], best_t, hit);
            }
        }
        for (unsigned m = m_scalar_edges; m != 0; m &= m - 1) {
            const int lane = __builtin_ctz(m);
            TriangleHit h;
            // The block's rows are the triangle's own floats (vertex form): the scalar test
            // on a copy of them is the test on the triangle.
            const Triangle t{{b.p[0][lane], b.p[1][lane], b.p[2][lane]},
                             {b.p[3][lane], b.p[4][lane], b.p[5][lane]},
                             {b.p[6][lane], b.p[7][lane], b.p[8][lane]}};
            if (!intersect_watertight(ray, w, t, best_t, h)) continue;
            if constexpr (AnyHit) return true;
            keep_closest(h, b.prim[lane], best_t, hit);
        }
    }
    return false;
}

/// Per-ray constants of the 4-lane Moller-Trumbore test.
struct MollerRay4 {
    __m128 org[3], dir[3], tmin;
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET explicit MollerRay4(const Ray& ray) : tmin(_mm_set1_ps(ray.tmin)) {
        for (int a = 0; a < 3; ++a) {
            org[a] = _mm_set1_ps(ray.org[a]);
            dir[a] = _mm_set1_ps(ray.dir[a]);
        }
    }
};

/// intersect_moller_trumbore (intersect_triangle.h) on the four lanes of each block of a leaf:
/// per lane the same IEEE operations in the same order (e1 and e2, taken at build time into the
/// edge-form blocks, pvec = dir x e2, det, u x det, qvec = tvec x e1, v and t x det, the tests
/// before the division, then 1 / det, t, u, v and the test on t; no fused multiply-adds under
/// -ffp-contract=off), so a lane passes exactly when the scalar test accepts its triangle, with
/// the same t, u and v. (The scalar test's early u' <= |det| is implied by v' >= 0 and
/// u' + v' <= |det|, as rounding is monotone, so the lanes skip it.) Only a block with a lane
/// that passes before the division divides: on the bunny's diffuse rays (1 thread) that took
/// 4.8% of the kernel's instructions and gave 6% more rays per second (performance.md part 14).
/// All lanes of a block are tested against the closest hit at the block's start, then folded in
/// with keep_closest (t <= closest so far; ties to the lowest prim), which gives the scalar
/// loop's answer in any lane order.
template <bool AnyHit>
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline bool leaf_moller4(const TriBlock4* blocks, std::uint32_t count,
                                                                   const MollerRay4& r, float& best_t, Hit& hit) {
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128 sign = _mm_set1_ps(-0.0f), inf = _mm_set1_ps(infinity);
    for (std::uint32_t base = 0; base < count; base += 4) {
        const TriBlock4& b = blocks[base / 4];
        // Edge-form blocks (TriBlock4): e1 and e2 as the scalar test computes them. Padding
        // lanes hold zeros, so their det is 0 and they fail |det| > 0: no lane mask is needed.
        const __m128 p0x = _mm_load_ps(b.p[0]), p0y = _mm_load_ps(b.p[1]), p0z = _mm_load_ps(b.p[2]);
        const __m128 e1x = _mm_load_ps(b.p[3]), e1y = _mm_load_ps(b.p[4]), e1z = _mm_load_ps(b.p[5]);
        const __m128 e2x = _mm_load_ps(b.p[6]), e2y = _mm_load_ps(b.p[7]), e2z = _mm_load_ps(b.p[8]);
        // pvec = cross(dir, e2)
        const __m128 pvx = _mm_sub_ps(_mm_mul_ps(r.dir[1], e2z), _mm_mul_ps(r.dir[2], e2y));
        const __m128 pvy = _mm_sub_ps(_mm_mul_ps(r.dir[2], e2x), _mm_mul_ps(r.dir[0], e2z));
        const __m128 pvz = _mm_sub_ps(_mm_mul_ps(r.dir[0], e2y), _mm_mul_ps(r.dir[1], e2x));
        const __m128 det =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(e1x, pvx), _mm_mul_ps(e1y, pvy)), _mm_mul_ps(e1z, pvz));
        const __m128 tvx = _mm_sub_ps(r.org[0], p0x), tvy = _mm_sub_ps(r.org[1], p0y),
                     tvz = _mm_sub_ps(r.org[2], p0z);
        const __m128 u_det = _mm_add_ps(_mm_add_ps(_mm_mul_ps(tvx, pvx), _mm_mul_ps(tvy, pvy)), _mm_mul_ps(tvz, pvz));
        // qvec = cross(tvec, e1)
        const __m128 qvx = _mm_sub_ps(_mm_mul_ps(tvy, e1z), _mm_mul_ps(tvz, e1y));
        const __m128 qvy = _mm_sub_ps(_mm_mul_ps(tvz, e1x), _mm_mul_ps(tvx, e1z));
        const __m128 qvz = _mm_sub_ps(_mm_mul_ps(tvx, e1y), _mm_mul_ps(tvy, e1x));
        const __m128 v_det = _mm_add_ps(_mm_add_ps(_mm_mul_ps(r.dir[0], qvx), _mm_mul_ps(r.dir[1], qvy)),
                                        _mm_mul_ps(r.dir[2], qvz));
        // The barycentric test before the division, with det's sign folded in: |det| in
        // (0, inf) (NaN fails), u * |det| >= 0, v * |det| >= 0, (u + v) * |det| <= |det|.
        const __m128 det_sign = _mm_and_ps(sign, det), abs_det = _mm_andnot_ps(sign, det);
        const __m128 us = _mm_xor_ps(u_det, det_sign), vs = _mm_xor_ps(v_det, det_sign);
        const __m128 inside =
            _mm_and_ps(_mm_and_ps(_mm_cmp_ps(abs_det, zero, _CMP_GT_OQ), _mm_cmp_ps(abs_det, inf, _CMP_LT_OQ)),
                       _mm_and_ps(_mm_and_ps(_mm_cmp_ps(us, zero, _CMP_GE_OQ), _mm_cmp_ps(vs, zero, _CMP_GE_OQ)),
                                  _mm_cmp_ps(_mm_add_ps(us, vs), abs_det, _CMP_LE_OQ)));
        // t, also before the division, against tmin only: t * |det| >= tmin * |det|.
        const __m128 t_det =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(e2x, qvx), _mm_mul_ps(e2y, qvy)), _mm_mul_ps(e2z, qvz));
        const __m128 ts = _mm_xor_ps(t_det, det_sign);
        const __m128 t_in = _mm_cmp_ps(ts, _mm_mul_ps(r.tmin, abs_det), _CMP_GE_OQ);
        unsigned m = unsigned(_mm_movemask_ps(_mm_and_ps(inside, t_in)));
        if (m == 0) continue;
        // Some lane passed: divide, and test the rounded t itself against [tmin, best_t].
        const __m128 inv_det = _mm_div_ps(one, det);
        const __m128 u = _mm_mul_ps(u_det, inv_det), v = _mm_mul_ps(v_det, inv_det), t = _mm_mul_ps(t_det, inv_det);
        const __m128 t_ok =
            _mm_and_ps(_mm_and_ps(_mm_cmp_ps(t, r.tmin, _CMP_GE_OQ), _mm_cmp_ps(t, _mm_set1_ps(best_t), _CMP_LE_OQ)),
                       _mm_cmp_ps(_mm_andnot_ps(sign, t), inf, _CMP_LT_OQ));
        m &= unsigned(_mm_movemask_ps(t_ok));
        if (m == 0) continue;
        if constexpr (AnyHit) return true;
        alignas(16) float tl[4], ul[4], vl[4];
        _mm_store_ps(tl, t);
        _mm_store_ps(ul, u);
        _mm_store_ps(vl, v);
        for (unsigned k = m; k != 0; k &= k - 1) {
            const int lane = __builtin_ctz(k);
            if (tl[lane] <= best_t) keep_closest(TriangleHit{tl[lane], ul[lane], vl[lane]}, b.prim[lane], best_t, hit);
        }
    }
    return false;
}

/// The SIMD leaves' per-ray constants for each triangle test.
template <TriangleTest Test>
struct LeafRay4;
template <>
struct LeafRay4<TriangleTest::watertight> : WatertightRay4 {
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET LeafRay4(const Ray& ray,
                                                        const TriangleTester<TriangleTest::watertight>& t)
        : WatertightRay4(ray, t.w) {}
};
template <>
struct LeafRay4<TriangleTest::moller_trumbore> : MollerRay4 {
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET LeafRay4(const Ray& ray,
                                                        const TriangleTester<TriangleTest::moller_trumbore>&)
        : MollerRay4(ray) {}
};

/// A leaf of `count` triangles in blocks[0 .. ceil(count / 4)) with the tester's test.
template <bool AnyHit>
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline bool leaf_simd4(
    const TriBlock4* blocks, std::uint32_t count, const Ray& ray,
    const TriangleTester<TriangleTest::watertight>& tester, const LeafRay4<TriangleTest::watertight>& r,
    float& best_t, Hit& hit) {
    return leaf_watertight4<AnyHit>(blocks, count, ray, tester.w, r, best_t, hit);
}
template <bool AnyHit>
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline bool leaf_simd4(
    const TriBlock4* blocks, std::uint32_t count, const Ray&,
    const TriangleTester<TriangleTest::moller_trumbore>&, const LeafRay4<TriangleTest::moller_trumbore>& r,
    float& best_t, Hit& hit) {
    return leaf_moller4<AnyHit>(blocks, count, r, best_t, hit);
}

/// The leaves every SIMD node test shares (its base class): TriBlock4 leaves, tested by
/// leaf_simd4 with the LeafRay4 the node test's RayData carries as `tri`.
struct SimdBlockLeaves {
    static constexpr bool block_leaves = true;  ///< leaves reference TriBlock4s
    template <bool AnyHit, TriangleTest Test>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool leaf(const TriBlock4* blocks, std::uint32_t count,
                                                                      const Ray& ray, const TriangleTester<Test>& tester,
                                                                      const auto& rd, float& best_t, Hit& hit) {
        return leaf_simd4<AnyHit>(blocks, count, ray, tester, rd.tri, best_t, hit);
    }
};

}  // namespace
}  // namespace boxwood::bvh
