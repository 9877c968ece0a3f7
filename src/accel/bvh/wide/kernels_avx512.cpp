// The wide BVH's AVX-512 kernels (F + VL): compares straight into mask registers, 4 children per
// xmm (width 4) or 8 per ymm (width 8). Compiled for AVX-512 through the target attribute only, so this file
// builds and links into portable binaries; call only when the CPU has AVX-512 F and VL.
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define BOXWOOD_WIDE_TARGET __attribute__((target("avx2,avx512f,avx512vl")))
#include "wide/wide_traverse.h"
#include "wide/leaf_simd4.h"

namespace boxwood::bvh {

namespace {

/// The same IEEE operations as intersect_box(), one child per lane: (plane - org) * inv,
/// entry = max(t_near, entry) and exit = min(t_far, exit), as max_ps(a, b) = a > b ? a : b
/// and min_ps(a, b) = a < b ? a : b, NaN handling included.
template <int W>
struct Avx512NodeTest;

template <>
struct Avx512NodeTest<8> : SimdBlockLeaves {
    /// The lo and hi rows load at fixed offsets and each gets the reciprocal of the role its
    /// plane plays for this ray (near or far); a blend on the direction's sign then picks the
    /// near and far distances. Same operations as intersect_box(), and no per-ray row indices
    /// to keep in registers (gcc spilled them and reloaded six per node).
    template <TriangleTest Test>
    struct RayData {
        __m256 org[3], inv_lo[3], inv_hi[3];
        __mmask8 hi_is_near[3];  ///< all lanes set when RayBoxPrecomp::negative (1 / dir's sign bit, -0.0 included)
        LeafRay4<Test> tri;
        [[gnu::always_inline]] BOXWOOD_WIDE_TARGET RayData(const WideRayBase& b, const Ray& ray,
                                                           const TriangleTester<Test>& tester)
            : tri(ray, tester) {
            for (int a = 0; a < 3; ++a) {
                const bool negative = b.box.negative[a];
                org[a] = _mm256_set1_ps(b.box.org[a]);
                inv_lo[a] = _mm256_set1_ps(negative ? b.box.inv_dir_far[a] : b.box.inv_dir_near[a]);
                inv_hi[a] = _mm256_set1_ps(negative ? b.box.inv_dir_near[a] : b.box.inv_dir_far[a]);
                hi_is_near[a] = negative ? __mmask8(0xFF) : __mmask8(0);
            }
        }
    };
    template <int Octant>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline unsigned test(const WideNode<8>& node, const auto& r,
                                                                          float tmin, float tmax, float* t_entry) {
        __m256 t0 = _mm256_set1_ps(tmin), t1 = _mm256_set1_ps(infinity);
        for (int a = 0; a < 3; ++a) {
            const __m256 t_lo = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bounds[a]), r.org[a]), r.inv_lo[a]);
            const __m256 t_hi =
                _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bounds[a + 3]), r.org[a]), r.inv_hi[a]);
            const __m256 t_near = _mm256_mask_blend_ps(r.hi_is_near[a], t_lo, t_hi);
            const __m256 t_far = _mm256_mask_blend_ps(r.hi_is_near[a], t_hi, t_lo);
            t0 = _mm256_max_ps(t_near, t0);
            t1 = _mm256_min_ps(t_far, t1);
        }
        t1 = _mm256_min_ps(_mm256_set1_ps(tmax), t1);
        _mm256_store_ps(t_entry, t0);
        return unsigned(_mm256_cmp_ps_mask(t0, t1, _CMP_LE_OQ));
    }
};

template <>
struct Avx512NodeTest<4> : SimdBlockLeaves {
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
        return unsigned(_mm_cmp_ps_mask(t0, t1, _CMP_LE_OQ));
    }
};

}  // namespace

WideBvh::KernelSet wide_kernels_avx512(int width, TriangleTest test) {
    return select_wide_kernels<Avx512NodeTest>(width, test);
}

}  // namespace boxwood::bvh

#else  // not x86: never selected (simd_isa_supported() is false)
#include "wide/wide_kernels.h"
namespace boxwood::bvh {
// Null kernels: the scalar ones would read triangles(), which a tree with block leaves does not
// keep; WideBvh's constructor checks that no kernel is null.
WideBvh::KernelSet wide_kernels_avx512(int, TriangleTest) { return {}; }
}  // namespace boxwood::bvh
#endif
