#pragma once
/// \file triangle.h
/// A triangle as three vertex positions: the unit that accelerators are built from.
#include <cmath>

#include "boxwood/core/bbox.h"

namespace boxwood {

/// Triangle (p0, p1, p2). Its index in a triangle array is its primitive id (DESIGN.md s.3).
struct Triangle {
    Vec3 p0, p1, p2;

    BBox bounds() const { return BBox::of_point(p0).extend(p1).extend(p2); }
    Vec3 centroid() const { return (p0 + p1 + p2) * (1.0f / 3.0f); }
};

/// True when the triangle has zero area (repeated or collinear vertices, decided exactly in
/// double precision) or a non-finite vertex. Such triangles can never be hit and are kept out
/// of the accelerators; their primitive ids are simply never returned.
inline bool is_degenerate(const Triangle& tri) {
    if (!is_finite(tri.p0) || !is_finite(tri.p1) || !is_finite(tri.p2)) return true;
    double e1[3] = {double(tri.p1.x) - tri.p0.x, double(tri.p1.y) - tri.p0.y,
                    double(tri.p1.z) - tri.p0.z};
    double e2[3] = {double(tri.p2.x) - tri.p0.x, double(tri.p2.y) - tri.p0.y,
                    double(tri.p2.z) - tri.p0.z};
    double cx = e1[1] * e2[2] - e1[2] * e2[1];
    double cy = e1[2] * e2[0] - e1[0] * e2[2];
    double cz = e1[0] * e2[1] - e1[1] * e2[0];
    return cx == 0.0 && cy == 0.0 && cz == 0.0;
}

}  // namespace boxwood
