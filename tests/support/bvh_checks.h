#pragma once
/// Structure checks for a built BVH, run after every build in the tests.
#include <span>

#include "boxwood/accel/bvh/bvh.h"

namespace boxwood::test {

/// Recounts everything from the node array and checks the invariants with gtest assertions:
/// children inside parents (and boxes tight), every non-degenerate triangle referenced exactly
/// once and no degenerate one, leaf sizes (SAH builders may keep up to 32 when no split is
/// cheaper), sibling pairs cache-line aligned, and stats (nodes, leaves, depth, SAH cost per
/// DESIGN.md s.3, bytes) equal to the recount.
void check_structure(const Bvh& bvh, std::span<const Triangle> input, int leaf_size, bool sah);

}  // namespace boxwood::test
