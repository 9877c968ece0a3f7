#pragma once
/// \file ray.h
/// Rays and hit records, laid out exactly like the binary .rays/.hits files (DESIGN.md s.4).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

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
/// (On the float bits, without branches: every kernel runs this once per ray.)
[[gnu::always_inline]] inline bool is_valid_ray(const Ray& r) {
    std::uint32_t b[8];  // ox oy oz tmin dx dy dz tmax
    std::memcpy(b, &r, sizeof b);
    constexpr std::uint32_t exponent = 0x7F800000u, magnitude = 0x7FFFFFFFu;
    auto finite = [](std::uint32_t x) { return unsigned((x & exponent) != exponent); };
    auto not_nan = [](std::uint32_t x) { return unsigned((x & magnitude) <= exponent); };
    const unsigned nonzero_dir = unsigned(((b[4] | b[5] | b[6]) & magnitude) != 0);
    return (finite(b[0]) & finite(b[1]) & finite(b[2]) & finite(b[4]) & finite(b[5]) & finite(b[6]) & nonzero_dir &
            not_nan(b[3]) & not_nan(b[7])) != 0;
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
