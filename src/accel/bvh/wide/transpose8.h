#pragma once
/// \file transpose8.h
/// Eight 32-byte rays (ox oy oz tmin dx dy dz tmax) to eight lane vectors, one per field: the
/// classic AVX 8x8 transpose (unpack, shuffle, lane permute). For the packet kernels' setup, in
/// registers (a scalar transpose through memory stalls the vector loads that follow it).
/// Include after defining BOXWOOD_WIDE_TARGET (an ISA with AVX at least).
#include <immintrin.h>

#include "boxwood/core/ray.h"

namespace boxwood::bvh {
namespace {

/// column[f] lane k = field f of *rays[k].
[[gnu::always_inline]] BOXWOOD_WIDE_TARGET inline void transpose_rays8(const Ray* const* rays, __m256 column[8]) {
    __m256 r[8];
    for (int k = 0; k < 8; ++k) r[k] = _mm256_loadu_ps(&rays[k]->org.x);
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    column[0] = _mm256_permute2f128_ps(u0, u4, 0x20);
    column[1] = _mm256_permute2f128_ps(u1, u5, 0x20);
    column[2] = _mm256_permute2f128_ps(u2, u6, 0x20);
    column[3] = _mm256_permute2f128_ps(u3, u7, 0x20);
    column[4] = _mm256_permute2f128_ps(u0, u4, 0x31);
    column[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
    column[6] = _mm256_permute2f128_ps(u2, u6, 0x31);
    column[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
}

}  // namespace
}  // namespace boxwood::bvh
