#pragma once
/// Structure checks for a built BVH, run after every build in the tests.
#include <span>
#include <string>

#include "boxwood/accel/bvh/bvh.h"

namespace boxwood::test {

/// Recounts everything from the node array and checks the invariants with gtest assertions:
/// children inside parents (and boxes tight), every non-degenerate triangle referenced exactly
/// once and no degenerate one, leaf sizes (SAH builders may keep up to 32 when no split is
/// cheaper), sibling pairs cache-line aligned, and stats (nodes, leaves, depth, SAH cost per
/// DESIGN.md s.3, bytes) equal to the recount.
/// The sbvh (stats().builder) references a triangle from one leaf or more, at most
/// floor(sbvh_budget x triangles) in all (stats().references), and its leaf boxes bound parts
/// of triangles: then every point of every triangle (vertices, edge and interior points) must
/// lie in a leaf box that references it, or a ray hitting it there would miss it.
void check_structure(const Bvh& bvh, std::span<const Triangle> input, int leaf_size, bool sah,
                     float sbvh_budget = 1.3f);

/// True for the builders whose leaves may keep up to 32 triangles (the SAH ones).
bool is_sah_builder(const std::string& builder);

}  // namespace boxwood::test
