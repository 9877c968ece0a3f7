#pragma once
/// \file bbox.h
/// Axis-aligned bounding box.
#include <limits>

#include "boxwood/core/vec3.h"

namespace boxwood {

/// Axis-aligned box [lo, hi]. The default box is empty (lo = +inf, hi = -inf), so
/// extending it by any point gives that point's box.
struct BBox {
    Vec3 lo{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
            std::numeric_limits<float>::infinity()};
    Vec3 hi{-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
            -std::numeric_limits<float>::infinity()};

    static BBox of_point(Vec3 p) { return {p, p}; }
    BBox& extend(Vec3 p) { lo = min(lo, p); hi = max(hi, p); return *this; }
    BBox& extend(const BBox& b) { lo = min(lo, b.lo); hi = max(hi, b.hi); return *this; }
    bool is_empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    Vec3 extent() const { return hi - lo; }
    Vec3 center() const { return (lo + hi) * 0.5f; }
    /// Surface area; 0 for an empty box. Computed in double so huge boxes do not overflow.
    double surface_area() const {
        if (is_empty()) return 0.0;
        double dx = double(hi.x) - lo.x, dy = double(hi.y) - lo.y, dz = double(hi.z) - lo.z;
        return 2.0 * (dx * dy + dy * dz + dz * dx);
    }
    int largest_axis() const {
        Vec3 e = extent();
        return e.x >= e.y ? (e.x >= e.z ? 0 : 2) : (e.y >= e.z ? 1 : 2);
    }
    bool contains(const BBox& b) const {
        return lo.x <= b.lo.x && lo.y <= b.lo.y && lo.z <= b.lo.z && hi.x >= b.hi.x &&
               hi.y >= b.hi.y && hi.z >= b.hi.z;
    }
};

inline BBox merge(BBox a, const BBox& b) { return a.extend(b); }

}  // namespace boxwood
