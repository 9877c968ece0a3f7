// The packet kernels on AVX-512 (F + VL): 16 lanes in a zmm register, 8 in a ymm register,
// compares into mask registers. Compiled for AVX-512 through the target attribute only; called
// only when the CPU has it (simd_isa_supported).
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
// GCC 12's 512-bit intrinsics pass _mm512_undefined_ps() as the merge source of unmasked
// operations, which -Wmaybe-uninitialized reports at every inlined use: a false positive.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define BOXWOOD_WIDE_TARGET __attribute__((target("avx2,avx512f,avx512vl")))
#include "wide/packet_traverse.h"
#include "wide/transpose8.h"
#include "wide/wide_kernels.h"

namespace boxwood::bvh {

namespace {

#define BW_INLINE [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline
#define BW_INLINE_FREE [[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline

/// Minimum / maximum of the 8 lanes of v (a shuffle tree).
BW_INLINE_FREE float reduce8_min(__m256 v) {
    __m128 m = _mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    m = _mm_min_ps(m, _mm_movehl_ps(m, m));
    return _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps(m, m, 1)));
}
BW_INLINE_FREE float reduce8_max(__m256 v) {
    __m128 m = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    m = _mm_max_ps(m, _mm_movehl_ps(m, m));
    return _mm_cvtss_f32(_mm_max_ss(m, _mm_shuffle_ps(m, m, 1)));
}

template <int N>
struct Avx512Lanes;

/// 16 lanes: one zmm. max_ps(a, b) / min_ps(a, b) are a > b ? a : b / a < b ? a : b.
template <>
struct Avx512Lanes<16> {
    using F = __m512;
    using M = __mmask16;
    BW_INLINE F set1(float x) { return _mm512_set1_ps(x); }
    BW_INLINE F load(const float* p) { return _mm512_load_ps(p); }
    BW_INLINE F add(F a, F b) { return _mm512_add_ps(a, b); }
    BW_INLINE F sub(F a, F b) { return _mm512_sub_ps(a, b); }
    BW_INLINE F mul(F a, F b) { return _mm512_mul_ps(a, b); }
    BW_INLINE F div(F a, F b) { return _mm512_div_ps(a, b); }
    BW_INLINE void store(float* p, F a) { _mm512_store_ps(p, a); }
    BW_INLINE void load_rays(const Ray* const* rays, F column[8]) {
        __m256 lo[8], hi[8];
        transpose_rays8(rays, lo);
        transpose_rays8(rays + 8, hi);
        for (int f = 0; f < 8; ++f)
            column[f] = _mm512_castpd_ps(
                _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(lo[f])), _mm256_castps_pd(hi[f]), 1));
    }
    BW_INLINE F max(F a, F b) { return _mm512_max_ps(a, b); }
    BW_INLINE F min(F a, F b) { return _mm512_min_ps(a, b); }
    BW_INLINE M le(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
    BW_INLINE M ge(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
    BW_INLINE F abs(F a) {
        return _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(0x7FFFFFFF)));
    }
    BW_INLINE M sign(F a) { return _mm512_cmplt_epi32_mask(_mm512_castps_si512(a), _mm512_setzero_si512()); }
    BW_INLINE M lt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
    BW_INLINE M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
    BW_INLINE M eq(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
    BW_INLINE M neq(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_NEQ_OQ); }
    BW_INLINE M finite(F a) {
        const F abs = _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(0x7FFFFFFF)));
        return _mm512_cmp_ps_mask(abs, _mm512_set1_ps(infinity), _CMP_LT_OQ);
    }
    BW_INLINE M m_or(M a, M b) { return M(a | b); }
    BW_INLINE M m_and(M a, M b) { return M(a & b); }
    BW_INLINE std::uint32_t bits(M m) { return m; }
    BW_INLINE float reduce_min(F a, std::uint32_t mask) {
        // Lanes off the mask become +inf, then the halves' minimum (GCC's
        // _mm512_mask_reduce_min_ps warns about its own uninitialized temporaries).
        const F v = _mm512_mask_blend_ps(__mmask16(mask), _mm512_set1_ps(infinity), a);
        return reduce8_min(_mm256_min_ps(_mm512_castps512_ps256(v), high_half(v)));
    }
    BW_INLINE float reduce_max(F a, std::uint32_t mask) {
        const F v = _mm512_mask_blend_ps(__mmask16(mask), _mm512_set1_ps(-infinity), a);
        return reduce8_max(_mm256_max_ps(_mm512_castps512_ps256(v), high_half(v)));
    }
    BW_INLINE __m256 high_half(F v) { return _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)); }
};

/// 8 lanes: one ymm, AVX-512VL compares into mask registers.
template <>
struct Avx512Lanes<8> {
    using F = __m256;
    using M = __mmask8;
    BW_INLINE F set1(float x) { return _mm256_set1_ps(x); }
    BW_INLINE F load(const float* p) { return _mm256_load_ps(p); }
    BW_INLINE F add(F a, F b) { return _mm256_add_ps(a, b); }
    BW_INLINE F sub(F a, F b) { return _mm256_sub_ps(a, b); }
    BW_INLINE F mul(F a, F b) { return _mm256_mul_ps(a, b); }
    BW_INLINE F div(F a, F b) { return _mm256_div_ps(a, b); }
    BW_INLINE void store(float* p, F a) { _mm256_store_ps(p, a); }
    BW_INLINE void load_rays(const Ray* const* rays, F column[8]) { transpose_rays8(rays, column); }
    BW_INLINE F max(F a, F b) { return _mm256_max_ps(a, b); }
    BW_INLINE F min(F a, F b) { return _mm256_min_ps(a, b); }
    BW_INLINE M le(F a, F b) { return _mm256_cmp_ps_mask(a, b, _CMP_LE_OQ); }
    BW_INLINE M ge(F a, F b) { return _mm256_cmp_ps_mask(a, b, _CMP_GE_OQ); }
    BW_INLINE F abs(F a) { return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF))); }
    BW_INLINE M sign(F a) { return _mm256_cmplt_epi32_mask(_mm256_castps_si256(a), _mm256_setzero_si256()); }
    BW_INLINE M lt(F a, F b) { return _mm256_cmp_ps_mask(a, b, _CMP_LT_OQ); }
    BW_INLINE M gt(F a, F b) { return _mm256_cmp_ps_mask(a, b, _CMP_GT_OQ); }
    BW_INLINE M eq(F a, F b) { return _mm256_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
    BW_INLINE M neq(F a, F b) { return _mm256_cmp_ps_mask(a, b, _CMP_NEQ_OQ); }
    BW_INLINE M finite(F a) {
        const F abs = _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF)));
        return _mm256_cmp_ps_mask(abs, _mm256_set1_ps(infinity), _CMP_LT_OQ);
    }
    BW_INLINE M m_or(M a, M b) { return M(a | b); }
    BW_INLINE M m_and(M a, M b) { return M(a & b); }
    BW_INLINE std::uint32_t bits(M m) { return m; }
    BW_INLINE float reduce_min(F a, std::uint32_t mask) {
        return reduce8_min(_mm256_mask_blend_ps(__mmask8(mask), _mm256_set1_ps(infinity), a));
    }
    BW_INLINE float reduce_max(F a, std::uint32_t mask) {
        return reduce8_max(_mm256_mask_blend_ps(__mmask8(mask), _mm256_set1_ps(-infinity), a));
    }
};

#undef BW_INLINE
#undef BW_INLINE_FREE

}  // namespace

WideBvh::PacketKernelSet packet_kernels_avx512(int width) { return select_packet_kernels<Avx512Lanes>(width); }

}  // namespace boxwood::bvh

#else  // not x86: never selected (simd_isa_supported() is false)
#include "wide/wide_kernels.h"
namespace boxwood::bvh {
WideBvh::PacketKernelSet packet_kernels_avx512(int width) { return packet_kernels_scalar(width); }
}  // namespace boxwood::bvh
#endif
