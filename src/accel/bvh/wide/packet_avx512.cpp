// The packet kernels on AVX-512 (F + VL): 8 lanes in a ymm register, 16 in two, compares into
// mask registers (AVX-512VL). Compiled for AVX-512 through the target attribute only; called
// only when the CPU has it (simd_isa_supported).
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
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
    /// a with its sign flipped where s has its sign bit set.
    BW_INLINE F xor_sign(F a, F s) { return _mm256_xor_ps(a, _mm256_and_ps(s, _mm256_set1_ps(-0.0f))); }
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

/// 16 lanes: two ymm registers (lanes 0-7, 8-15) with AVX-512VL compares into one 16-bit mask.
/// Measured faster than one zmm register here (bunny primary rays in 4x4 tiles, 1 thread, thread
/// CPU time: 29.8-30.2 against 28.6-29.4 Mrays/s); 512-bit operations take two ports' worth.
template <>
struct Avx512Lanes<16> {
    struct F {
        __m256 lo, hi;
    };
    using M = __mmask16;
    BW_INLINE F set1(float x) { return {_mm256_set1_ps(x), _mm256_set1_ps(x)}; }
    BW_INLINE F load(const float* p) { return {_mm256_load_ps(p), _mm256_load_ps(p + 8)}; }
    BW_INLINE F add(F a, F b) { return {_mm256_add_ps(a.lo, b.lo), _mm256_add_ps(a.hi, b.hi)}; }
    BW_INLINE F sub(F a, F b) { return {_mm256_sub_ps(a.lo, b.lo), _mm256_sub_ps(a.hi, b.hi)}; }
    BW_INLINE F mul(F a, F b) { return {_mm256_mul_ps(a.lo, b.lo), _mm256_mul_ps(a.hi, b.hi)}; }
    BW_INLINE F div(F a, F b) { return {_mm256_div_ps(a.lo, b.lo), _mm256_div_ps(a.hi, b.hi)}; }
    BW_INLINE void store(float* p, F a) {
        _mm256_store_ps(p, a.lo);
        _mm256_store_ps(p + 8, a.hi);
    }
    BW_INLINE void load_rays(const Ray* const* rays, F column[8]) {
        __m256 lo[8], hi[8];
        transpose_rays8(rays, lo);
        transpose_rays8(rays + 8, hi);
        for (int f = 0; f < 8; ++f) column[f] = {lo[f], hi[f]};
    }
    BW_INLINE F max(F a, F b) { return {_mm256_max_ps(a.lo, b.lo), _mm256_max_ps(a.hi, b.hi)}; }
    BW_INLINE F min(F a, F b) { return {_mm256_min_ps(a.lo, b.lo), _mm256_min_ps(a.hi, b.hi)}; }
    template <int Cmp>
    BW_INLINE M cmp(F a, F b) {
        return M(unsigned(_mm256_cmp_ps_mask(a.lo, b.lo, Cmp)) | unsigned(_mm256_cmp_ps_mask(a.hi, b.hi, Cmp)) << 8);
    }
    BW_INLINE M le(F a, F b) { return cmp<_CMP_LE_OQ>(a, b); }
    BW_INLINE M ge(F a, F b) { return cmp<_CMP_GE_OQ>(a, b); }
    BW_INLINE M lt(F a, F b) { return cmp<_CMP_LT_OQ>(a, b); }
    BW_INLINE M gt(F a, F b) { return cmp<_CMP_GT_OQ>(a, b); }
    BW_INLINE M eq(F a, F b) { return cmp<_CMP_EQ_OQ>(a, b); }
    BW_INLINE M neq(F a, F b) { return cmp<_CMP_NEQ_OQ>(a, b); }
    BW_INLINE F abs(F a) { return {Avx512Lanes<8>::abs(a.lo), Avx512Lanes<8>::abs(a.hi)}; }
    BW_INLINE M sign(F a) { return M(unsigned(Avx512Lanes<8>::sign(a.lo)) | unsigned(Avx512Lanes<8>::sign(a.hi)) << 8); }
    BW_INLINE F xor_sign(F a, F s) { return {Avx512Lanes<8>::xor_sign(a.lo, s.lo), Avx512Lanes<8>::xor_sign(a.hi, s.hi)}; }
    BW_INLINE M finite(F a) {
        return M(unsigned(Avx512Lanes<8>::finite(a.lo)) | unsigned(Avx512Lanes<8>::finite(a.hi)) << 8);
    }
    BW_INLINE M m_or(M a, M b) { return M(a | b); }
    BW_INLINE M m_and(M a, M b) { return M(a & b); }
    BW_INLINE std::uint32_t bits(M m) { return m; }
    BW_INLINE float reduce_min(F a, std::uint32_t mask) {
        const __m256 lo = _mm256_mask_blend_ps(__mmask8(mask), _mm256_set1_ps(infinity), a.lo);
        const __m256 hi = _mm256_mask_blend_ps(__mmask8(mask >> 8), _mm256_set1_ps(infinity), a.hi);
        return reduce8_min(_mm256_min_ps(lo, hi));
    }
    BW_INLINE float reduce_max(F a, std::uint32_t mask) {
        const __m256 lo = _mm256_mask_blend_ps(__mmask8(mask), _mm256_set1_ps(-infinity), a.lo);
        const __m256 hi = _mm256_mask_blend_ps(__mmask8(mask >> 8), _mm256_set1_ps(-infinity), a.hi);
        return reduce8_max(_mm256_max_ps(lo, hi));
    }
};

#undef BW_INLINE
#undef BW_INLINE_FREE

}  // namespace

WideBvh::PacketKernelSet packet_kernels_avx512(int width, TriangleTest test) {
    return select_packet_kernels<Avx512Lanes>(width, test);
}

}  // namespace boxwood::bvh

#else  // not x86: never selected (simd_isa_supported() is false)
#include "wide/wide_kernels.h"
namespace boxwood::bvh {
// Null kernels, as in the single-ray stub: WideBvh's constructor checks them.
WideBvh::PacketKernelSet packet_kernels_avx512(int, TriangleTest) { return {}; }
}  // namespace boxwood::bvh
#endif
