// The BIH's structure after every build: every non-degenerate triangle in exactly one leaf,
// every triangle inside the volume its ancestors' clip planes bound, leaf sizes, the depth cap,
// and stats equal to a recount. Exactness against brute force is in
// tests/property/test_accel_vs_brute.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "boxwood/accel/bih/bih.h"
#include "synthetic.h"

namespace boxwood {
namespace {

struct Recount {
    std::uint64_t nodes = 0, leaves = 0, max_depth = 0, oversized_leaves = 0;
    double sah = 0.0;
    std::vector<int> seen;  ///< times each leaf-order slot is covered by a leaf
};

void walk(const Bih& bih, std::uint32_t index, const BBox& volume, std::uint64_t depth, std::size_t leaf_size,
          Recount& r, double root_area) {
    ASSERT_LT(index, bih.nodes().size());
    const BihNode& node = bih.nodes()[index];
    r.nodes++;
    r.max_depth = std::max(r.max_depth, depth);
    const double weight = volume.surface_area() / root_area;
    if (node.is_leaf()) {
        r.leaves++;
        r.sah += weight * double(node.count());
        if (node.count() > leaf_size && depth < std::uint64_t(Bih::max_depth)) {
            // Only centres no plane can separate may share an oversized leaf.
            const auto centre = [&](std::uint32_t i) {
                const BBox b = bih.triangles()[i].bounds();
                return b.lo * 0.5f + b.hi * 0.5f;
            };
            for (std::uint32_t i = node.first + 1; i < node.first + node.count(); ++i)
                if (!(centre(i) == centre(node.first))) {
                    r.oversized_leaves++;
                    break;
                }
        }
        ASSERT_LE(std::uint64_t(node.first) + node.count(), bih.triangles().size());
        for (std::uint32_t i = node.first; i < node.first + node.count(); ++i) {
            r.seen[i]++;
            // Every triangle lies inside the volume bounded by its ancestors' planes, so a ray
            // that hits it passes through every node above it.
            const BBox b = bih.triangles()[i].bounds();
            ASSERT_TRUE(volume.contains(b)) << "triangle " << bih.prim_ids()[i] << " pokes out of its leaf's volume";
        }
        return;
    }
    r.sah += weight;
    const int a = node.axis();
    ASSERT_GT(node.child(), index);
    BBox left = volume, right = volume;
    left.hi[a] = std::min(volume.hi[a], node.clip[0]);
    right.lo[a] = std::max(volume.lo[a], node.clip[1]);
    walk(bih, node.child(), left, depth + 1, leaf_size, r, root_area);
    walk(bih, node.child() + 1, right, depth + 1, leaf_size, r, root_area);
}

Recount check_structure(const Bih& bih, const std::vector<Triangle>& input, std::size_t leaf_size) {
    const AccelStats s = bih.stats();
    EXPECT_EQ(s.accel, "bih");
    EXPECT_EQ(s.builder, "");
    EXPECT_EQ(s.triangles, input.size());
    std::uint64_t degenerate = 0;
    for (const Triangle& t : input) degenerate += is_degenerate(t);
    EXPECT_EQ(s.degenerate, degenerate);
    Recount r;
    if (bih.triangles().empty()) {
        EXPECT_TRUE(bih.nodes().empty());
        return r;
    }
    r.seen.assign(bih.triangles().size(), 0);
    walk(bih, 0, bih.bounds(), 0, leaf_size, r, bih.bounds().surface_area());
    EXPECT_EQ(r.nodes, bih.nodes().size()) << "unreachable nodes";
    EXPECT_EQ(s.nodes, r.nodes);
    EXPECT_EQ(s.leaves, r.leaves);
    EXPECT_EQ(s.nodes, 2 * s.leaves - 1);
    EXPECT_EQ(s.max_depth, r.max_depth);
    EXPECT_LE(s.max_depth, std::uint64_t(Bih::max_depth));
    EXPECT_NEAR(s.sah_cost, r.sah, 1e-9 * r.sah);
    EXPECT_EQ(s.references, bih.triangles().size());
    EXPECT_EQ(s.bytes, bih.nodes().size() * 16 + bih.triangles().size() * 40);
    // Exactly once each: every slot in one leaf, and the ids a permutation of the kept ones.
    for (std::size_t i = 0; i < r.seen.size(); ++i) EXPECT_EQ(r.seen[i], 1) << "slot " << i;
    std::set<std::uint32_t> ids(bih.prim_ids().begin(), bih.prim_ids().end());
    EXPECT_EQ(ids.size(), input.size() - degenerate);
    for (std::size_t i = 0; i < bih.triangles().size(); ++i) {
        const std::uint32_t id = bih.prim_ids()[i];
        EXPECT_LT(id, input.size());
        if (id < input.size()) {
            EXPECT_FALSE(is_degenerate(input[id]));
            EXPECT_TRUE(std::memcmp(&bih.triangles()[i], &input[id], sizeof(Triangle)) == 0);
        }
    }
    return r;
}

TEST(BihStructure, SyntheticScenes) {
    std::vector<std::pair<std::string, std::vector<Triangle>>> scenes = {
        {"soup", test::random_soup(3000, 21)},
        {"quads", test::axis_aligned_quads(6)},
        {"sphere", test::closed_sphere({0, 0, 0}, 1, 3)},
        {"hostile", test::hostile_triangles(22)},
        {"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}},
        {"empty", {}},
    };
    std::vector<Triangle> sorted;
    for (int i = 0; i < 3000; ++i) {
        const float x = float(i) * 0.01f;
        sorted.push_back({{x, 0, 0}, {x + 0.005f, 1, 0}, {x, 0, 1}});
    }
    scenes.push_back({"sorted", sorted});
    for (const auto& [name, tris] : scenes)
        for (int leaf_size : {1, 4, 16}) {
            SCOPED_TRACE(name + " leaf " + std::to_string(leaf_size));
            BuildOptions options;
            options.accel = "bih";
            options.leaf_size = leaf_size;
            const Bih bih(tris, options);
            const Recount r = check_structure(bih, tris, std::size_t(leaf_size));
            // A leaf exceeds the leaf size only when its triangles share one centre (the two
            // halves of a quad, duplicates). The hostile case is exempt: with coordinates
            // up to 1e30 and 40 centres packed around one point, the float halving of the split
            // box can run out of resolution before it separates them.
            if (name != "hostile") {
                EXPECT_EQ(r.oversized_leaves, 0u);
            } else {
                EXPECT_LE(r.oversized_leaves, 4u);
            }
            if (tris.size() > 100) {
                EXPECT_GT(bih.stats().leaves, tris.size() / (2 * std::size_t(leaf_size) + 2));
            }
        }
}

TEST(BihStructure, IdenticalTrianglesEndInOneLeaf) {
    const std::vector<Triangle> same(500, Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    BuildOptions options;
    options.accel = "bih";
    const Bih bih(same, options);
    check_structure(bih, same, 4);
    EXPECT_EQ(bih.stats().leaves, 1u);  // no plane separates equal centres
}

TEST(BihStructure, DepthCapOnAListLikeInput) {
    // Exponentially spaced triangles: each split peels off about half of the remaining range,
    // and the halving of the split box must still stop within the depth cap.
    std::vector<Triangle> tris;
    for (int i = 0; i < 3000; ++i) {
        const float x = std::ldexp(1.0f, i % 120 - 60) * (1.0f + float(i) * 1e-4f);
        tris.push_back({{x, 0, 0}, {x * 1.0001f, 1e-3f, 0}, {x, 0, 1e-3f}});
    }
    BuildOptions options;
    options.accel = "bih";
    options.leaf_size = 1;
    const Bih bih(tris, options);
    check_structure(bih, tris, 1);
    EXPECT_LE(bih.stats().max_depth, 64u);
    EXPECT_EQ(bih.stats().depth_limit, 64u);
}

}  // namespace
}  // namespace boxwood
