#pragma once
/// \file closest_hit.h
/// The one rule every accelerator (and brute force, by testing in id order) uses to fold a
/// triangle hit into the closest hit so far. Bit-identical agreement with brute force rests on it.
#include <cstdint>

#include "boxwood/core/ray.h"
#include "boxwood/geometry/intersect_triangle.h"

namespace boxwood {

/// `h` passed the triangle test with tmax = best_t, so h.t <= best_t. A closer t wins; on an
/// exact tie the lower primitive id wins. Returns true when `hit` changed.
[[gnu::always_inline]] inline bool keep_closest(const TriangleHit& h, std::uint32_t prim, float& best_t, Hit& hit) {
    if (!(h.t < best_t || prim < hit.prim)) return false;
    best_t = h.t;
    hit = {h.t, prim, h.u, h.v};
    return true;
}

}  // namespace boxwood
