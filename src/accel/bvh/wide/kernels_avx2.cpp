// The wide BVH's AVX2 kernels: 4 children per SSE/AVX register (width 4) or 8 per AVX
// register (width 8). Compiled for AVX2 through the target attribute only, so this file
// builds and links into portable binaries; call only when the CPU has AVX2.
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>

#include <cmath>  // std::signbit in a debug check
#define BOXWOOD_WIDE_TARGET __attribute__((target("avx2")))
#include "wide/wide_traverse.h"
#include "wide/leaf_simd4.h"

namespace boxwood::bvh {

namespace {

/// The entries and the hit mask of intersect_box(), one child per lane, with its IEEE
/// operations: (plane - org) * inv, entry = max(t_near, entry) and exit = min(t_far, exit), as
/// max_ps(a, b) = a > b ? a : b and min_ps(a, b) = a < b ? a : b, NaN handling included (the
/// 8-wide test starts the exit at tmax, see there).
template <int W>
struct Avx2NodeTest;

/// Lane `Lane` of v in all eight lanes.
template <int Lane>
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline __m256 broadcast_lane(__m128 v) {
    return _mm256_broadcastss_ps(_mm_shuffle_ps(v, v, _MM_SHUFFLE(Lane, Lane, Lane, Lane)));
}

template <>
struct Avx2NodeTest<8> : SimdBlockLeaves {
    /// As the AVX-512 test: lo and hi rows at fixed offsets, each with the reciprocal of its
    /// plane's role for this ray, and a blend on the direction's sign picks near and far.
    template <TriangleTest Test>
    struct RayData {
        /// inv_lo also serves as the blend mask of the blended copy: its sign bit is the
        /// reciprocal direction's, RayBoxPrecomp::negative (-0.0 included), so no register holds a
        /// separate mask (bunny, Moller-Trumbore, 1 thread: primary rays +3%, measured before the
        /// octant copies, which need no mask, took over forward rays).
        __m256 org[3], inv_lo[3], inv_hi[3];
        LeafRay4<Test> tri;
        [[gnu::always_inline]] BOXWOOD_WIDE_TARGET RayData(const WideRayBase& b, const Ray& ray,
                                                           const TriangleTester<Test>& tester)
            : tri(ray, tester) {
            // The three axes at once, without a branch on the signs: lo takes the far
            // reciprocal where the direction is negative, whose sign bit the near reciprocal
            // carries (RayBoxPrecomp::negative). Then one broadcast per axis.
            const __m128 near = _mm_load_ps(b.box.inv_dir_near), far = _mm_load_ps(b.box.inv_dir_far);
            const __m128 lo = _mm_blendv_ps(near, far, near), hi = _mm_blendv_ps(far, near, near);
            const __m128 o = _mm_load_ps(b.box.org);
            org[0] = broadcast_lane<0>(o), inv_lo[0] = broadcast_lane<0>(lo), inv_hi[0] = broadcast_lane<0>(hi);
            org[1] = broadcast_lane<1>(o), inv_lo[1] = broadcast_lane<1>(lo), inv_hi[1] = broadcast_lane<1>(hi);
            org[2] = broadcast_lane<2>(o), inv_lo[2] = broadcast_lane<2>(lo), inv_hi[2] = broadcast_lane<2>(hi);
            for (int a = 0; a < 3; ++a) {
                BOXWOOD_DCHECK(std::signbit(_mm256_cvtss_f32(inv_lo[a])) == (b.box.negative[a] != 0));
                BOXWOOD_DCHECK(_mm256_cvtss_f32(inv_lo[a]) == (b.box.negative[a] ? b.box.inv_dir_far[a] : b.box.inv_dir_near[a]));
                BOXWOOD_DCHECK(_mm256_cvtss_f32(inv_hi[a]) == (b.box.negative[a] ? b.box.inv_dir_near[a] : b.box.inv_dir_far[a]));
            }
        }
    };
    static constexpr bool octant_kernels = true;
    /// Octant >= 0: the direction's signs are known at compile time, so each axis's near and far
    /// rows are fixed and no blend picks them (the same values as the blends give).
    /// The exits start at tmax rather than at infinity with a last min against tmax (as
    /// intersect_box() does): the same mask for every input, as tmax is never NaN (a NaN exit is
    /// skipped by either form) and t1 is only compared, never stored (a -0 / +0 tie may differ).
    /// That frees the register that held infinity.
    template <int Octant>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline unsigned test(const WideNode<8>& node, const auto& r,
                                                                          float tmin, float tmax, float* t_entry) {
        __m256 t0 = _mm256_set1_ps(tmin), t1 = _mm256_set1_ps(tmax);
        if constexpr (Octant >= 0) {
            for (int a = 0; a < 3; ++a) {
                const bool negative = (Octant >> a & 1) != 0;
                const int near_row = negative ? a + 3 : a, far_row = negative ? a : a + 3;
                const __m256 t_near = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bounds[near_row]), r.org[a]),
                                                    negative ? r.inv_hi[a] : r.inv_lo[a]);
                const __m256 t_far = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bounds[far_row]), r.org[a]),
                                                   negative ? r.inv_lo[a] : r.inv_hi[a]);
                t0 = _mm256_max_ps(t_near, t0);
                t1 = _mm256_min_ps(t_far, t1);
            }
            _mm256_store_ps(t_entry, t0);
            return unsigned(_mm256_movemask_ps(_mm256_cmp_ps(t0, t1, _CMP_LE_OQ)));
        }
        for (int a = 0; a < 3; ++a) {
            const __m256 t_lo = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bounds[a]), r.org[a]), r.inv_lo[a]);
            const __m256 t_hi =
                _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bounds[a + 3]), r.org[a]), r.inv_hi[a]);
            const __m256 t_near = _mm256_blendv_ps(t_lo, t_hi, r.inv_lo[a]);
            const __m256 t_far = _mm256_blendv_ps(t_hi, t_lo, r.inv_lo[a]);
            t0 = _mm256_max_ps(t_near, t0);
            t1 = _mm256_min_ps(t_far, t1);
        }
        _mm256_store_ps(t_entry, t0);
        return unsigned(_mm256_movemask_ps(_mm256_cmp_ps(t0, t1, _CMP_LE_OQ)));
    }
};

template <>
struct Avx2NodeTest<4> : SimdBlockLeaves {
    template <TriangleTest Test>
    struct RayData {
        __m128 org[3], inv_near[3], inv_far[3];
        int near_row[3], far_row[3];
        LeafRay4<Test> tri;
        [[gnu::always_inline]] BOXWOOD_WIDE_TARGET RayData(const WideRayBase& b, const Ray& ray,
                                                           const TriangleTester<Test>& tester)
            : tri(ray, tester) {
            for (int a = 0; a < 3; ++a) {
                org[a] = _mm_set1_ps(b.box.org[a]);
                inv_near[a] = _mm_set1_ps(b.box.inv_dir_near[a]);
                inv_far[a] = _mm_set1_ps(b.box.inv_dir_far[a]);
                near_row[a] = b.near_row[a];
                far_row[a] = b.far_row[a];
            }
        }
    };
    template <int Octant>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline unsigned test(const WideNode<4>& node, const auto& r,
                                                                          float tmin, float tmax, float* t_entry) {
        __m128 t0 = _mm_set1_ps(tmin), t1 = _mm_set1_ps(infinity);
        for (int a = 0; a < 3; ++a) {
            const __m128 t_near = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.bounds[r.near_row[a]]), r.org[a]), r.inv_near[a]);
            const __m128 t_far = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.bounds[r.far_row[a]]), r.org[a]), r.inv_far[a]);
            t0 = _mm_max_ps(t_near, t0);
            t1 = _mm_min_ps(t_far, t1);
        }
        t1 = _mm_min_ps(_mm_set1_ps(tmax), t1);
        _mm_store_ps(t_entry, t0);
        return unsigned(_mm_movemask_ps(_mm_cmp_ps(t0, t1, _CMP_LE_OQ)));
    }
};

}  // namespace

WideBvh::KernelSet wide_kernels_avx2(int width, TriangleTest test) {
    return select_wide_kernels<Avx2NodeTest>(width, test);
}

}  // namespace boxwood::bvh

#else  // not x86: never selected (simd_isa_supported() is false)
#include "wide/wide_kernels.h"
namespace boxwood::bvh {
// Null kernels: the scalar ones would read triangles(), which a tree with block leaves does not
// keep; WideBvh's constructor checks that no kernel is null.
WideBvh::KernelSet wide_kernels_avx2(int, TriangleTest) { return {}; }
}  // namespace boxwood::bvh
#endif
