#pragma once
/// \file ray_box.h
/// The conservative slab test with per-ray precomputation: robust for axis-parallel and -0.0
/// directions, for direction components whose reciprocal overflows, and for t < 0.
///
/// Why it is conservative. Let t* = (plane - org) / d be a slab distance in exact arithmetic and
/// c the precomputed reciprocal it is evaluated with, t = fl(fl(plane - org) * c). The float
/// subtraction keeps the exact sign (and is exact when its result is subnormal), so t has the
/// sign of t*. Rounding is monotone, so if the real product fl(plane - org) * c lies on the safe
/// side of t*, t lies on the same side of fl(t*), even when it underflows or overflows:
///  - t* >= 0 (the forward half, t in [0, inf)): an entry must not grow and an exit must not
///    shrink, so entries use |c| <= |1/d| ("shrunk") and exits |c| >= |1/d| ("enlarged").
///  - t* <= 0 (the backward half, t in (-inf, 0]): the other way round, entries enlarged (more
///    negative) and exits shrunk (towards 0).
/// With c = fl(1/d) * (1 -+ 2*gamma(5)), the four roundings (subtraction, reciprocal, scale,
/// product) move t by at most gamma(4) relatively, so the scale keeps t a few ulps on the safe
/// side of t*: a box whose exact entry equals the closest hit so far is still visited, and exact
/// ties resolve to the lowest primitive id as in brute force. Entries and exits of the same ray
/// and box are compared only with each other, with tmin and with the closest hit, so the test
/// never loses a box the exact ray meets within the half it is evaluated for.
///
/// Overflow: for 0 < |d| < 2^-128 (denormals), 1/d rounds to +-inf. An enlarged reciprocal may
/// be infinite (the product is then +-inf with the right sign, or NaN for a zero difference,
/// see below), but a shrunk one may not: +-inf * positive difference puts a box that the ray
/// enters at t = 1e21 at t = inf. The shrunk reciprocal is clamped to +-FLT_MAX * (1 - 2*gamma(5)),
/// whose magnitude is still below |1/d| (> FLT_MAX). A zero component keeps +-inf in both: the
/// ray never crosses such a slab, and a finite reciprocal would make it seem to.
///
/// The halves: which reciprocal is safe depends on the sign of t, which is per box, not per
/// ray. A per-box choice would cost an abs and an FMA per plane; instead a ray whose range
/// starts before 0 is traversed twice (bvh::forward_half_needed in traverse.h): once with the backward
/// reciprocals over [tmin, tmax] (exact for every box the ray meets at some t <= 0; boxes it
/// meets only at t > 0 may be visited or not, their hits are real hits either way), then with
/// the forward ones over [0, closest hit]. Rays with tmin >= 0, nearly all, take one pass
/// with exactly the operations of the plain slab test.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "boxwood/accel/bvh/bvh_node.h"
#include "boxwood/core/ray.h"

namespace boxwood::bvh {

/// gamma(n) = n*eps/(1 - n*eps), eps = 2^-24 (the float error bound of n roundings).
constexpr float gamma_bound(int n) { return float(n) * 0x1p-24f / (1.0f - float(n) * 0x1p-24f); }
/// Ize 2013 ("Robust BVH ray traversal") scales each slab's exit distance by 1 + 2*gamma(3), so
/// rounding never loses a box the exact ray touches. We fold the factor into per-ray
/// reciprocals instead, which takes one multiply off every box test; their own rounding costs
/// one more eps, so we use 2*gamma(5) to stay conservative.
inline constexpr float slab_enlarge = 1.0f + 2.0f * gamma_bound(5);
inline constexpr float slab_shrink = 1.0f - 2.0f * gamma_bound(5);

/// Which half of the ray's parameter range a RayBoxPrecomp is conservative for.
enum class RayHalf : std::uint8_t {
    forward,   ///< t >= 0: entries shrunk, exits enlarged
    backward,  ///< t <= 0: entries enlarged, exits shrunk
};

/// The reciprocal of d scaled towards 0, never infinite unless d is zero: |result| <= |1/d|.
[[gnu::always_inline]] inline float shrunk_reciprocal(float d) {
    const float inv = 1.0f / d;  // +-inf for a zero component: IEEE, no fast-math
    if (std::isinf(inv) && d != 0.0f)
        return std::copysign(std::numeric_limits<float>::max(), inv) * slab_shrink;
    return inv * slab_shrink;
}
/// The reciprocal of d scaled away from 0 (+-inf when it overflows): |result| >= |1/d|.
[[gnu::always_inline]] inline float enlarged_reciprocal(float d) { return (1.0f / d) * slab_enlarge; }

/// Per-ray constants of the slab test, computed once per ray (and half). The arrays have a
/// fourth lane so the set-up can run on whole SSE registers; lane 3 is a by-product (of the
/// ray's tmin or tmax) that no test reads.
struct alignas(16) RayBoxPrecomp {
    float org[4];
    float inv_dir_near[4];  ///< the conservative reciprocal for entries (near planes)
    float inv_dir_far[4];   ///< the conservative reciprocal for exits (far planes)
    std::uint32_t negative[4];  ///< 1 where the reciprocal direction is negative (incl. -0.0 -> -inf)

    [[gnu::always_inline]] explicit RayBoxPrecomp(const Ray& ray, RayHalf half = RayHalf::forward) {
#if defined(__SSE2__)
        set_sse2(ray, half);
#else
        set_scalar(ray, half);
#endif
    }

    /// The direction's octant: bit a set when axis a's reciprocal is negative.
    [[gnu::always_inline]] unsigned octant() const { return negative[0] | negative[1] << 1 | negative[2] << 2; }

    /// The readable definition, one axis at a time (the set-up without SSE2; the tests compare
    /// set_sse2 with it bit for bit).
    void set_scalar(const Ray& ray, RayHalf half) {
        for (int a = 0; a < 3; ++a) {
            org[a] = ray.org[a];
            const float shrunk = shrunk_reciprocal(ray.dir[a]), enlarged = enlarged_reciprocal(ray.dir[a]);
            inv_dir_near[a] = half == RayHalf::forward ? shrunk : enlarged;
            inv_dir_far[a] = half == RayHalf::forward ? enlarged : shrunk;
            // The sign bit of the reciprocal, not d >= 0: -0.0 must select the far plane first.
            negative[a] = std::signbit(1.0f / ray.dir[a]) ? 1u : 0u;
        }
        org[3] = inv_dir_near[3] = inv_dir_far[3] = 0.0f;
        negative[3] = 0;
    }

#if defined(__SSE2__)
    /// The same IEEE operations on the three axes at once: one division for the three
    /// reciprocals, and shrunk_reciprocal's clamp as a mask rather than a branch per axis (a
    /// random direction's signs and the clamp were three to five scalar branches and three
    /// divisions per ray in the wide kernels' set-up).
    [[gnu::always_inline]] void set_sse2(const Ray& ray, RayHalf half) {
        static_assert(offsetof(Ray, tmin) == 12 && offsetof(Ray, dir) == 16 && offsetof(Ray, tmax) == 28);
        const __m128 o = _mm_loadu_ps(&ray.org.x);  // ox oy oz tmin
        const __m128 d = _mm_loadu_ps(&ray.dir.x);  // dx dy dz tmax
        const __m128 sign = _mm_set1_ps(-0.0f);
        const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), d);
        // shrunk_reciprocal: 1/d overflowed (|1/d| = inf with d != 0) -> +-FLT_MAX, then the scale.
        const __m128 overflowed = _mm_and_ps(_mm_cmpeq_ps(_mm_andnot_ps(sign, inv), _mm_set1_ps(infinity)),
                                             _mm_cmpneq_ps(d, _mm_setzero_ps()));
        const __m128 clamped = _mm_or_ps(_mm_and_ps(inv, sign), _mm_set1_ps(std::numeric_limits<float>::max()));
        const __m128 shrunk = _mm_mul_ps(_mm_or_ps(_mm_and_ps(overflowed, clamped), _mm_andnot_ps(overflowed, inv)),
                                         _mm_set1_ps(slab_shrink));
        const __m128 enlarged = _mm_mul_ps(inv, _mm_set1_ps(slab_enlarge));
        _mm_store_ps(org, o);
        _mm_store_ps(inv_dir_near, half == RayHalf::forward ? shrunk : enlarged);
        _mm_store_ps(inv_dir_far, half == RayHalf::forward ? enlarged : shrunk);
        _mm_store_si128(reinterpret_cast<__m128i*>(negative), _mm_srli_epi32(_mm_castps_si128(inv), 31));
    }
#endif
};

/// direction_octant()'s readable definition (the build without SSE2 uses it; the tests compare
/// the two).
[[gnu::always_inline]] inline unsigned direction_octant_scalar(const Ray& ray) {
    return unsigned(std::signbit(ray.dir.x)) | unsigned(std::signbit(ray.dir.y)) << 1 |
           unsigned(std::signbit(ray.dir.z)) << 2;
}

/// RayBoxPrecomp::octant() straight from the direction's sign bits (the reciprocal's sign is
/// the direction's, -0.0 included), without waiting for the reciprocals' division: a branch on
/// it (the wide kernels' octant dispatch, which random directions mispredict) resolves sooner.
[[gnu::always_inline]] inline unsigned direction_octant(const Ray& ray) {
#if defined(__SSE2__)
    return unsigned(_mm_movemask_ps(_mm_loadu_ps(&ray.dir.x))) & 7u;
#else
    return direction_octant_scalar(ray);
#endif
}

/// Slab test of a node's box against [tmin, tmax]. On a hit, t_entry is the entry distance
/// (>= tmin). A NaN from 0 * inf (origin on a slab plane of an axis-parallel ray) is ignored by
/// the comparisons, so it counts as inside that slab and can never turn a hit into a miss.
/// Conservative for boxes the ray meets within the precomputation's half (see the file comment).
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
