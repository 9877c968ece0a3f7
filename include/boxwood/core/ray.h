#pragma once
/// \file ray.h
/// Rays and hit records, laid out exactly like the binary .rays/.hits files (DESIGN.md s.4).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "boxwood/core/vec3.h"

namespace boxwood {

inline constexpr float infinity = std::numeric_limits<float>::infinity();
inline constexpr std::uint32_t invalid_prim = 0xFFFFFFFFu;

/// A ray o + t*d for t in [tmin, tmax]; d need not be unit length (t is in units of |d|).
/// 32 bytes: ox oy oz tmin dx dy dz tmax, the layout of a .rays record and of Embree's RTCRay.
struct Ray {
    Vec3 org;
    float tmin = 0.0f;
    Vec3 dir;
    float tmax = infinity;
};
static_assert(sizeof(Ray) == 32, "Ray must match the 32-byte .rays record");

/// False for rays that can never hit: a NaN or infinite origin or direction component, a zero
/// direction, or a NaN tmin/tmax. Every accelerator answers such rays with a miss.
/// (On the float bits, without branches: every kernel runs this once per ray. With SSE2, all
/// eight fields at once: about 15 instructions against 50 for the scalar bits. The test compares
/// it with the readable definition, tests/unit/test_triangle.cpp.)
[[gnu::always_inline]] inline bool is_valid_ray(const Ray& r) {
#if defined(__SSE2__)
    const __m128i first = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&r));       // ox oy oz tmin
    const __m128i second = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&r) + 1);  // dx dy dz tmax
    const __m128i magnitude = _mm_set1_epi32(0x7FFFFFFF);
    const __m128i a = _mm_and_si128(first, magnitude), b = _mm_and_si128(second, magnitude);
    // Bad when |bits| exceeds the lane's limit: below the exponent mask for a coordinate (inf and
    // NaN are bad), the mask itself for tmin and tmax (only NaN is bad). Signed compares are
    // right here: magnitudes are below 2^31.
    const __m128i limit = _mm_setr_epi32(0x7F7FFFFF, 0x7F7FFFFF, 0x7F7FFFFF, 0x7F800000);
    const __m128i bad = _mm_or_si128(_mm_cmpgt_epi32(a, limit), _mm_cmpgt_epi32(b, limit));
    const int zero_dir = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(b, _mm_setzero_si128()))) & 7;
    return (_mm_movemask_epi8(bad) == 0) & (zero_dir != 7);
#else
    std::uint32_t b[8];  // ox oy oz tmin dx dy dz tmax
    std::memcpy(b, &r, sizeof b);
    constexpr std::uint32_t exponent = 0x7F800000u, magnitude = 0x7FFFFFFFu;
    auto finite = [](std::uint32_t x) { return unsigned((x & exponent) != exponent); };
    auto not_nan = [](std::uint32_t x) { return unsigned((x & magnitude) <= exponent); };
    const unsigned nonzero_dir = unsigned(((b[4] | b[5] | b[6]) & magnitude) != 0);
    return (finite(b[0]) & finite(b[1]) & finite(b[2]) & finite(b[4]) & finite(b[5]) & finite(b[6]) & nonzero_dir &
            not_nan(b[3]) & not_nan(b[7])) != 0;
#endif
}

/// Closest-hit record: 16 bytes, the layout of a .hits record. On a miss t = +inf and
/// prim = invalid_prim. Barycentrics: p = (1-u-v)*p0 + u*p1 + v*p2.
struct Hit {
    float t = infinity;
    std::uint32_t prim = invalid_prim;
    float u = 0.0f;
    float v = 0.0f;

    bool is_hit() const { return prim != invalid_prim; }
};
static_assert(sizeof(Hit) == 16, "Hit must match the 16-byte .hits record");

}  // namespace boxwood
