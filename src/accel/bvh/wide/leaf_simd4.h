#pragma once
/// \file leaf_simd4.h
/// The watertight triangle test (intersect_watertight in intersect_triangle.h) on the four
/// lanes of a TriBlock4: per lane the same IEEE operations in the same order as the scalar
/// inside/outside test (SSE mul/sub/add never fuse), so the lanes it rejects are exactly the
/// ones the scalar test rejects. Every other lane (the ray's line passes through the triangle,
/// or an edge function is exactly 0, or a sum is not finite) goes to the scalar test itself,
/// which computes t, u, v in double. Hits are applied lane by lane in leaf order with the
/// scalar kernel's rule (t <= closest so far; ties to the lowest prim).
/// Include after defining BOXWOOD_WIDE_TARGET (an ISA with SSE4.1 at least).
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
    int kx, ky, kz;
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET WatertightRay4(const Ray& ray, const WatertightRay& w)
        : sx(_mm_set1_ps(w.sx)), sy(_mm_set1_ps(w.sy)), sz(_mm_set1_ps(w.sz)), tmin(_mm_set1_ps(ray.tmin)),
          kx(w.kx), ky(w.ky), kz(w.kz) {
        org[0] = _mm_set1_ps(ray.org[kx]);
        org[1] = _mm_set1_ps(ray.org[ky]);
        org[2] = _mm_set1_ps(ray.org[kz]);
    }
};

/// Tests the `count` triangles of a leaf stored in blocks[0 .. ceil(count / 4)).
template <bool AnyHit>
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline bool leaf_watertight4(const TriBlock4* blocks, std::uint32_t count,
                                                                       const Ray& ray, const WatertightRay& w,
                                                                       const WatertightRay4& r, const Triangle* tris,
                                                                       float& best_t, Hit& hit) {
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
        // Every lane the ray passes through (and every fallback lane) goes to the scalar test,
        // which computes t, u, v in double: the SIMD part rejects the misses, which are most.
        const unsigned m_scalar = m_scalar_edges | (valid & m_inside);
        for (unsigned m = m_scalar; m != 0; m &= m - 1) {
            const int lane = __builtin_ctz(m);
            TriangleHit h;
            if (!intersect_watertight(ray, w, tris[b.tri[lane]], best_t, h)) continue;
            if constexpr (AnyHit) return true;
            keep_closest(h, b.prim[lane], best_t, hit);
        }
    }
    return false;
}

}  // namespace
}  // namespace boxwood::bvh
