// The packet kernels on AVX2: 8 lanes in a ymm register, 16 in two; masks are vector masks
// until the traversal asks for bits (movemask). Compiled for AVX2 through the target attribute
// only; called only when the CPU has it (simd_isa_supported).
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define BOXWOOD_WIDE_TARGET __attribute__((target("avx2")))
#include "wide/packet_traverse.h"
#include "wide/transpose8.h"
#include "wide/wide_kernels.h"

namespace boxwood::bvh {

namespace {

#define BW_INLINE [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline

/// One ymm of 8 lanes. max_ps(a, b) / min_ps(a, b) are a > b ? a : b / a < b ? a : b.
struct Ymm {
    BW_INLINE __m256 cmp_le(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
    BW_INLINE __m256 abs(__m256 a) { return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF))); }
    /// The lanes of mask8 as a vector mask.
    BW_INLINE __m256 lanes(std::uint32_t mask8) {
        const __m256i bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        return _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int(mask8)), bit), bit));
    }
    /// Lanes off the mask become +inf (-inf), then a shuffle tree of minimums (maximums).
    BW_INLINE float reduce_min(__m256 a, std::uint32_t mask8) {
        const __m256 v = _mm256_blendv_ps(_mm256_set1_ps(infinity), a, lanes(mask8));
        __m128 m = _mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
        m = _mm_min_ps(m, _mm_movehl_ps(m, m));
        return _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps(m, m, 1)));
    }
    BW_INLINE float reduce_max(__m256 a, std::uint32_t mask8) {
        const __m256 v = _mm256_blendv_ps(_mm256_set1_ps(-infinity), a, lanes(mask8));
        __m128 m = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
        m = _mm_max_ps(m, _mm_movehl_ps(m, m));
        return _mm_cvtss_f32(_mm_max_ss(m, _mm_shuffle_ps(m, m, 1)));
    }
    BW_INLINE __m256 sign(__m256 a) { return _mm256_castsi256_ps(_mm256_srai_epi32(_mm256_castps_si256(a), 31)); }
    /// a with its sign flipped where s has its sign bit set.
    BW_INLINE __m256 xor_sign(__m256 a, __m256 s) { return _mm256_xor_ps(a, _mm256_and_ps(s, _mm256_set1_ps(-0.0f))); }
};

template <int N>
struct Avx2Lanes;

template <>
struct Avx2Lanes<8> {
    using F = __m256;
    using M = __m256;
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
    BW_INLINE M le(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
    BW_INLINE M ge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
    BW_INLINE F abs(F a) { return Ymm::abs(a); }
    BW_INLINE M sign(F a) { return Ymm::sign(a); }
    BW_INLINE F xor_sign(F a, F s) { return Ymm::xor_sign(a, s); }
    BW_INLINE M lt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
    BW_INLINE M gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
    BW_INLINE M eq(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
    BW_INLINE M neq(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_NEQ_OQ); }
    BW_INLINE M finite(F a) { return _mm256_cmp_ps(Ymm::abs(a), _mm256_set1_ps(infinity), _CMP_LT_OQ); }
    BW_INLINE M m_or(M a, M b) { return _mm256_or_ps(a, b); }
    BW_INLINE M m_and(M a, M b) { return _mm256_and_ps(a, b); }
    BW_INLINE std::uint32_t bits(M m) { return std::uint32_t(_mm256_movemask_ps(m)); }
    BW_INLINE float reduce_min(F a, std::uint32_t mask) { return Ymm::reduce_min(a, mask); }
    BW_INLINE float reduce_max(F a, std::uint32_t mask) { return Ymm::reduce_max(a, mask); }
};

/// 16 lanes: two ymm registers, lanes 0-7 in lo and 8-15 in hi.
template <>
struct Avx2Lanes<16> {
    struct F {
        __m256 lo, hi;
    };
    using M = F;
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
    BW_INLINE M le(F a, F b) { return {_mm256_cmp_ps(a.lo, b.lo, _CMP_LE_OQ), _mm256_cmp_ps(a.hi, b.hi, _CMP_LE_OQ)}; }
    BW_INLINE M ge(F a, F b) { return {_mm256_cmp_ps(a.lo, b.lo, _CMP_GE_OQ), _mm256_cmp_ps(a.hi, b.hi, _CMP_GE_OQ)}; }
    BW_INLINE F abs(F a) { return {Ymm::abs(a.lo), Ymm::abs(a.hi)}; }
    BW_INLINE M sign(F a) { return {Ymm::sign(a.lo), Ymm::sign(a.hi)}; }
    BW_INLINE F xor_sign(F a, F s) { return {Ymm::xor_sign(a.lo, s.lo), Ymm::xor_sign(a.hi, s.hi)}; }
    BW_INLINE M lt(F a, F b) { return {_mm256_cmp_ps(a.lo, b.lo, _CMP_LT_OQ), _mm256_cmp_ps(a.hi, b.hi, _CMP_LT_OQ)}; }
    BW_INLINE M gt(F a, F b) { return {_mm256_cmp_ps(a.lo, b.lo, _CMP_GT_OQ), _mm256_cmp_ps(a.hi, b.hi, _CMP_GT_OQ)}; }
    BW_INLINE M eq(F a, F b) { return {_mm256_cmp_ps(a.lo, b.lo, _CMP_EQ_OQ), _mm256_cmp_ps(a.hi, b.hi, _CMP_EQ_OQ)}; }
    BW_INLINE M neq(F a, F b) {
        return {_mm256_cmp_ps(a.lo, b.lo, _CMP_NEQ_OQ), _mm256_cmp_ps(a.hi, b.hi, _CMP_NEQ_OQ)};
    }
    BW_INLINE M finite(F a) {
        const __m256 inf = _mm256_set1_ps(infinity);
        return {_mm256_cmp_ps(Ymm::abs(a.lo), inf, _CMP_LT_OQ), _mm256_cmp_ps(Ymm::abs(a.hi), inf, _CMP_LT_OQ)};
    }
    BW_INLINE M m_or(M a, M b) { return {_mm256_or_ps(a.lo, b.lo), _mm256_or_ps(a.hi, b.hi)}; }
    BW_INLINE M m_and(M a, M b) { return {_mm256_and_ps(a.lo, b.lo), _mm256_and_ps(a.hi, b.hi)}; }
    BW_INLINE std::uint32_t bits(M m) {
        return std::uint32_t(_mm256_movemask_ps(m.lo)) | std::uint32_t(_mm256_movemask_ps(m.hi)) << 8;
    }
    BW_INLINE float reduce_min(F a, std::uint32_t mask) {
        const float lo = (mask & 0xFFu) ? Ymm::reduce_min(a.lo, mask & 0xFFu) : infinity;
        const float hi = (mask >> 8) ? Ymm::reduce_min(a.hi, mask >> 8) : infinity;
        return lo < hi ? lo : hi;
    }
    BW_INLINE float reduce_max(F a, std::uint32_t mask) {
        const float lo = (mask & 0xFFu) ? Ymm::reduce_max(a.lo, mask & 0xFFu) : -infinity;
        const float hi = (mask >> 8) ? Ymm::reduce_max(a.hi, mask >> 8) : -infinity;
        return lo > hi ? lo : hi;
    }
};

#undef BW_INLINE

}  // namespace

WideBvh::PacketKernelSet packet_kernels_avx2(int width, TriangleTest test) {
    return select_packet_kernels<Avx2Lanes>(width, test);
}

}  // namespace boxwood::bvh

#else  // not x86: never selected (simd_isa_supported() is false)
#include "wide/wide_kernels.h"
namespace boxwood::bvh {
// Null kernels, as in the single-ray stub: WideBvh's constructor checks them.
WideBvh::PacketKernelSet packet_kernels_avx2(int, TriangleTest) { return {}; }
}  // namespace boxwood::bvh
#endif
