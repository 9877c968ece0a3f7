#include "bvh_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

namespace boxwood::test {

namespace {
BBox box_of(const BvhNode& n) { return {{n.lo[0], n.lo[1], n.lo[2]}, {n.hi[0], n.hi[1], n.hi[2]}}; }

}  // namespace

bool is_sah_builder(const std::string& builder) {
    return builder.find("sah") != std::string::npos || builder == "sbvh";
}

namespace {

/// Box test in double with a relative tolerance far below a float ulp (the sample points are
/// computed in double, the leaf boxes are floats rounded outwards).
bool contains_point(const BBox& b, const double p[3]) {
    for (int a = 0; a < 3; ++a) {
        const double tol = 1e-12 * (std::fabs(p[a]) + 1e-30);
        if (p[a] < double(b.lo[a]) - tol || p[a] > double(b.hi[a]) + tol) return false;
    }
    return true;
}

/// Every sampled point of every triangle lies in a leaf box that references the triangle.
void check_coverage(std::span<const Triangle> input, const std::vector<std::vector<BBox>>& leaf_boxes) {
    static const double bary[][3] = {{1, 0, 0},         {0, 1, 0},          {0, 0, 1},         {0.5, 0.5, 0},
                                     {0, 0.5, 0.5},     {0.5, 0, 0.5},      {0.25, 0.25, 0.5}, {0.125, 0.75, 0.125},
                                     {0.6, 0.3, 0.1},   {1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.9, 0.05, 0.05},
                                     {0.01, 0.02, 0.97}, {0.3, 0.7, 0}, {0.999, 0, 0.001}};
    std::size_t missing = 0;
    for (std::size_t prim = 0; prim < input.size(); ++prim) {
        if (is_degenerate(input[prim])) continue;
        const Triangle& t = input[prim];
        for (const auto& w : bary) {
            double p[3];
            for (int a = 0; a < 3; ++a) p[a] = w[0] * t.p0[a] + w[1] * t.p1[a] + w[2] * t.p2[a];
            bool found = false;
            for (const BBox& b : leaf_boxes[prim]) found = found || contains_point(b, p);
            if (!found && ++missing <= 5)
                ADD_FAILURE() << "triangle " << prim << ": point (" << p[0] << "," << p[1] << "," << p[2]
                              << ") is in no leaf that references the triangle";
        }
    }
    EXPECT_EQ(missing, 0u);
}

}  // namespace

void check_structure(const Bvh& bvh, std::span<const Triangle> input, int leaf_size, bool sah, float sbvh_budget) {
    const auto& nodes = bvh.nodes();
    const AccelStats s = bvh.stats();
    const bool spatial = s.builder == "sbvh";
    std::size_t non_degenerate = 0;
    for (const auto& t : input) non_degenerate += !is_degenerate(t);
    EXPECT_EQ(s.triangles, input.size());
    EXPECT_EQ(s.degenerate, input.size() - non_degenerate);
    if (spatial) {
        EXPECT_EQ(s.references, bvh.triangles().size());
        ASSERT_GE(bvh.triangles().size(), non_degenerate);
        EXPECT_LE(bvh.triangles().size(),
                  std::max<std::size_t>(non_degenerate, std::size_t(double(sbvh_budget) * double(non_degenerate))));
    } else {
        EXPECT_EQ(s.references, 0u);
        ASSERT_EQ(bvh.triangles().size(), non_degenerate);
    }
    ASSERT_EQ(bvh.prim_ids().size(), bvh.triangles().size());
    if (non_degenerate == 0) {
        EXPECT_TRUE(nodes.empty());
        EXPECT_EQ(s.sah_cost, 0.0);
        return;
    }
    std::vector<int> referenced(input.size(), 0);
    std::vector<std::vector<BBox>> leaf_boxes(spatial ? input.size() : 0);
    std::uint64_t leaves = 0, max_depth = 0, reached = 0;
    double cost = 0.0;
    const double root_area = box_of(nodes[0]).surface_area();
    std::function<void(std::uint32_t, std::uint64_t)> walk = [&](std::uint32_t i, std::uint64_t depth) {
        ASSERT_LT(i, nodes.size());
        const BvhNode& n = nodes[i];
        const BBox box = box_of(n);
        ++reached;
        max_depth = std::max(max_depth, depth);
        if (n.is_leaf()) {
            ++leaves;
            cost += box.surface_area() / root_area * n.count();
            // SAH builders may keep a larger leaf when no split is cheaper, up to 32 triangles.
            EXPECT_LE(n.count(), std::uint32_t(sah ? std::max(leaf_size, 32) : leaf_size)) << "leaf " << i;
            ASSERT_LE(n.index + n.count(), bvh.triangles().size());
            BBox tight;
            for (std::uint32_t k = n.index; k < n.index + n.count(); ++k) {
                const std::uint32_t prim = bvh.prim_ids()[k];
                ASSERT_LT(prim, input.size());
                referenced[prim]++;
                EXPECT_FALSE(is_degenerate(input[prim]));
                const Triangle& t = bvh.triangles()[k];
                EXPECT_TRUE(t.p0 == input[prim].p0 && t.p1 == input[prim].p1 && t.p2 == input[prim].p2);
                tight.extend(input[prim].bounds());
                if (spatial) {
                    // A leaf box bounds parts of its triangles: it must meet each of them.
                    const BBox tb = input[prim].bounds();
                    EXPECT_FALSE((BBox{max(tb.lo, box.lo), min(tb.hi, box.hi)}.is_empty()))
                        << "triangle " << prim << " does not meet leaf " << i;
                    leaf_boxes[prim].push_back(box);
                } else {
                    EXPECT_TRUE(box.contains(input[prim].bounds())) << "triangle " << prim << " outside leaf " << i;
                }
            }
            if (spatial) {
                EXPECT_TRUE(tight.contains(box)) << "leaf box larger than its triangles, node " << i;
            } else {
                EXPECT_TRUE(tight.lo == box.lo && tight.hi == box.hi) << "leaf box not tight, node " << i;
            }
            return;
        }
        cost += box.surface_area() / root_area;
        ASSERT_LT(n.index + 1, nodes.size());
        EXPECT_GT(n.index, i) << "children must come after their parent";
        EXPECT_EQ(n.index % 2, 0u) << "sibling pairs share a cache line";
        for (std::uint32_t c : {n.index, n.index + 1}) {
            EXPECT_TRUE(box.contains(box_of(nodes[c]))) << "child " << c << " outside parent " << i;
            walk(c, depth + 1);
        }
        // Parent box is the union of its children (tight).
        BBox u = merge(box_of(nodes[n.index]), box_of(nodes[n.index + 1]));
        EXPECT_TRUE(u.lo == box.lo && u.hi == box.hi) << "inner box not tight, node " << i;
    };
    walk(0, 0);
    for (std::size_t p = 0; p < input.size(); ++p) {
        if (is_degenerate(input[p]) || !spatial) {
            EXPECT_EQ(referenced[p], is_degenerate(input[p]) ? 0 : 1) << "triangle " << p;
        } else {
            EXPECT_GE(referenced[p], 1) << "triangle " << p;
        }
    }
    if (spatial) check_coverage(input, leaf_boxes);
    EXPECT_EQ(s.nodes, reached);
    EXPECT_EQ(nodes.size(), reached + (nodes.size() > 1 ? 1 : 0)) << "only the pad slot is unreachable";
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(nodes.data()) % 64, 0u);
    EXPECT_EQ(s.leaves, leaves);
    EXPECT_EQ(s.nodes, 2 * leaves - 1) << "a binary tree with no empty nodes";
    EXPECT_EQ(s.max_depth, max_depth);
    EXPECT_NEAR(s.sah_cost, cost, 1e-9 * cost);
    EXPECT_LT(max_depth, 128u);
    EXPECT_EQ(s.bytes, nodes.size() * 32 + bvh.triangles().size() * (sizeof(Triangle) + 4));
    EXPECT_GT(s.build_ms, 0.0);
}


}  // namespace boxwood::test
