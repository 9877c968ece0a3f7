#pragma once
/// \file float4.h
/// A 4-wide float vector: SSE where the compiler targets it, plain scalar code otherwise.
/// The one place (with its siblings in core/simd/) where intrinsics appear.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#define BOXWOOD_FLOAT4_SSE 1
#endif
#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace boxwood::simd {

/// Whether int(x) is defined: x is not NaN and truncates into int's range. SSE's conversion
/// gives INT_MIN for every other x; int(x) of one would be undefined (such x come from a bin scale
/// that overflowed to +inf, over a centroid extent of a few denormals).
inline bool fits_int(float x) { return x > -2147483648.0f && x < 2147483648.0f; }
/// trunc(x) clamped to [lo, hi], as SSE's conversion and a clamp give it: lo where !fits_int(x).
inline int truncate_clamped(float x, int lo, int hi) { return fits_int(x) ? std::clamp(int(x), lo, hi) : lo; }

struct alignas(16) Float4 {
#if BOXWOOD_FLOAT4_SSE
    __m128 v;
    Float4() = default;  // uninitialised, like the intrinsic type: arrays of them cost nothing
    explicit Float4(__m128 x) : v(x) {}
    explicit Float4(float s) : v(_mm_set1_ps(s)) {}
    Float4(float x, float y, float z, float w) : v(_mm_setr_ps(x, y, z, w)) {}
    static Float4 load(const float* p) { return Float4(_mm_loadu_ps(p)); }
    void store(float* p) const { _mm_storeu_ps(p, v); }
    float operator[](int i) const {
        alignas(16) float f[4];
        _mm_store_ps(f, v);
        return f[i];
    }
#else
    float v[4];
    Float4() = default;
    explicit Float4(float s) : v{s, s, s, s} {}
    Float4(float x, float y, float z, float w) : v{x, y, z, w} {}
    /// The 16 bytes at p, whatever they hold (as _mm_loadu_ps reads them).
    static Float4 load(const float* p) {
        Float4 r;
        std::memcpy(r.v, p, sizeof r.v);
        return r;
    }
    void store(float* p) const { std::copy(v, v + 4, p); }
    float operator[](int i) const { return v[i]; }
#endif
};

#if BOXWOOD_FLOAT4_SSE
inline Float4 operator+(Float4 a, Float4 b) { return Float4(_mm_add_ps(a.v, b.v)); }
inline Float4 operator-(Float4 a, Float4 b) { return Float4(_mm_sub_ps(a.v, b.v)); }
inline Float4 operator*(Float4 a, Float4 b) { return Float4(_mm_mul_ps(a.v, b.v)); }
inline Float4 min(Float4 a, Float4 b) { return Float4(_mm_min_ps(a.v, b.v)); }
inline Float4 max(Float4 a, Float4 b) { return Float4(_mm_max_ps(a.v, b.v)); }
inline Float4 abs(Float4 a) { return Float4(_mm_andnot_ps(_mm_set1_ps(-0.0f), a.v)); }
/// Lane masks (all bits set where true) and their use: ordered compares, false with a NaN.
inline Float4 greater_equal(Float4 a, Float4 b) { return Float4(_mm_cmpge_ps(a.v, b.v)); }
inline Float4 less_equal(Float4 a, Float4 b) { return Float4(_mm_cmple_ps(a.v, b.v)); }
inline Float4 finite(Float4 a) {
    return Float4(_mm_cmplt_ps(abs(a).v, _mm_set1_ps(std::numeric_limits<float>::infinity())));
}
inline Float4 operator&(Float4 a, Float4 b) { return Float4(_mm_and_ps(a.v, b.v)); }
/// Lane k of `a` where lane k of `mask` is set, else of `b`.
inline Float4 select(Float4 mask, Float4 a, Float4 b) { return Float4(_mm_blendv_ps(b.v, a.v, mask.v)); }
/// The mask of lane `lane` alone (0 <= lane < 4).
inline Float4 lane_mask(int lane) {
    return Float4(_mm_castsi128_ps(_mm_cmpeq_epi32(_mm_setr_epi32(0, 1, 2, 3), _mm_set1_epi32(lane))));
}
/// Whether a > b in any of the first three lanes.
inline bool any_greater3(Float4 a, Float4 b) { return (_mm_movemask_ps(_mm_cmpgt_ps(a.v, b.v)) & 7) != 0; }
/// `a` with lane 3 set to 0.0f (for records that keep an integer's bits in lane 3: arithmetic
/// on them could meet denormals and their slow path).
inline Float4 zero_lane3(Float4 a) { return Float4(_mm_blend_ps(a.v, _mm_setzero_ps(), 8)); }
/// Truncates each lane to int, clamps to [lo, hi], and writes the first three lanes.
inline void to_clamped_int3(Float4 a, int lo, int hi, int out[3]) {
    __m128i i = _mm_cvttps_epi32(a.v);
    i = _mm_max_epi32(_mm_min_epi32(i, _mm_set1_epi32(hi)), _mm_set1_epi32(lo));
    alignas(16) int tmp[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(tmp), i);
    out[0] = tmp[0], out[1] = tmp[1], out[2] = tmp[2];
}
/// Bit k set where lane k, truncated to int as to_clamped_int3 truncates it, is below `bound`
/// (lanes that do not fit an int truncate to INT_MIN, so they are below).
inline unsigned truncated_below(Float4 a, int bound) {
    const __m128i i = _mm_cvttps_epi32(a.v);
    return unsigned(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmplt_epi32(i, _mm_set1_epi32(bound)))));
}
#else
#define BOXWOOD_FLOAT4_LANEWISE(name, expr)                                           \
    inline Float4 name(Float4 a, Float4 b) {                                          \
        Float4 r;                                                                     \
        for (int k = 0; k < 4; ++k) r.v[k] = expr;                                    \
        return r;                                                                     \
    }
BOXWOOD_FLOAT4_LANEWISE(operator+, a.v[k] + b.v[k])
BOXWOOD_FLOAT4_LANEWISE(operator-, a.v[k] - b.v[k])
BOXWOOD_FLOAT4_LANEWISE(operator*, a.v[k] * b.v[k])
// min and max as SSE's: the second operand on ties (+0 against -0) and with a NaN.
BOXWOOD_FLOAT4_LANEWISE(min, a.v[k] < b.v[k] ? a.v[k] : b.v[k])
BOXWOOD_FLOAT4_LANEWISE(max, a.v[k] > b.v[k] ? a.v[k] : b.v[k])
/// Masks hold all bits set (true) or none in a lane.
inline float mask_lane(bool t) { return std::bit_cast<float>(t ? 0xffffffffu : 0u); }
BOXWOOD_FLOAT4_LANEWISE(greater_equal, mask_lane(a.v[k] >= b.v[k]))
BOXWOOD_FLOAT4_LANEWISE(less_equal, mask_lane(a.v[k] <= b.v[k]))
BOXWOOD_FLOAT4_LANEWISE(operator&, std::bit_cast<float>(std::bit_cast<std::uint32_t>(a.v[k]) & std::bit_cast<std::uint32_t>(b.v[k])))
#undef BOXWOOD_FLOAT4_LANEWISE
inline Float4 abs(Float4 a) {
    Float4 r;
    for (int k = 0; k < 4; ++k) r.v[k] = std::bit_cast<float>(std::bit_cast<std::uint32_t>(a.v[k]) & 0x7fffffffu);
    return r;
}
inline Float4 finite(Float4 a) {
    Float4 r;
    for (int k = 0; k < 4; ++k) r.v[k] = mask_lane(abs(a).v[k] < std::numeric_limits<float>::infinity());
    return r;
}
inline Float4 select(Float4 mask, Float4 a, Float4 b) {
    Float4 r;
    for (int k = 0; k < 4; ++k) r.v[k] = std::bit_cast<std::int32_t>(mask.v[k]) < 0 ? a.v[k] : b.v[k];
    return r;
}
inline Float4 lane_mask(int lane) {
    Float4 r;
    for (int k = 0; k < 4; ++k) r.v[k] = mask_lane(k == lane);
    return r;
}
inline bool any_greater3(Float4 a, Float4 b) { return a.v[0] > b.v[0] || a.v[1] > b.v[1] || a.v[2] > b.v[2]; }
inline Float4 zero_lane3(Float4 a) { return {a.v[0], a.v[1], a.v[2], 0.0f}; }
inline void to_clamped_int3(Float4 a, int lo, int hi, int out[3]) {
    for (int k = 0; k < 3; ++k) out[k] = truncate_clamped(a.v[k], lo, hi);
}
inline unsigned truncated_below(Float4 a, int bound) {
    unsigned mask = 0;
    for (int k = 0; k < 4; ++k) {
        const float x = a.v[k];
        mask |= unsigned(!fits_int(x) || int(x) < bound) << k;  // SSE's INT_MIN is below
    }
    return mask;
}
#endif

/// lo then hi to p[0 .. 8): one 32-byte store where AVX is there (binned SAH's bin reset writes
/// every empty bin so), else two.
inline void store_pair(float* p, Float4 lo, Float4 hi) {
#if BOXWOOD_FLOAT4_SSE && defined(__AVX__)
    _mm256_storeu_ps(p, _mm256_set_m128(hi.v, lo.v));
#else
    lo.store(p);
    hi.store(p + 4);
#endif
}

/// Half the surface area of the box [lo, hi] (first three lanes): dx*dy + dy*dz + dz*dx,
/// summed in that order. With SSE the three products are one multiply of d by (dy, dz, dx), the
/// same roundings as the scalar form's (a product does not depend on its operands' order); it
/// runs in the binned builder's sweep, twice per bin boundary.
inline float half_area(Float4 lo, Float4 hi) {
#if BOXWOOD_FLOAT4_SSE
    const __m128 d = _mm_sub_ps(hi.v, lo.v);
    const __m128 p = _mm_mul_ps(d, _mm_shuffle_ps(d, d, _MM_SHUFFLE(3, 0, 2, 1)));  // dx*dy, dy*dz, dz*dx
    const __m128 xy_yz = _mm_add_ss(p, _mm_movehdup_ps(p));
    return _mm_cvtss_f32(_mm_add_ss(xy_yz, _mm_movehl_ps(p, p)));
#else
    const Float4 d = hi - lo;
    const float dx = d[0], dy = d[1], dz = d[2];
    return dx * dy + dy * dz + dz * dx;
#endif
}

}  // namespace boxwood::simd
