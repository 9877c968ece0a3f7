// The BVH's structure after every build: children inside parents, every non-degenerate
// triangle referenced exactly once, no empty nodes, leaf sizes, and stats equal to a recount.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include "boxwood/accel/bvh/bvh.h"
#include "boxwood/core/error.h"
#include "bvh_checks.h"
#include "synthetic.h"

namespace boxwood {
namespace {

const char* builders[] = {"median-alternate", "median-longest", "sweep-sah", "binned-sah"};

TEST(BvhStructure, EveryBuilderOnSyntheticScenes) {
    std::vector<std::pair<std::string, std::vector<Triangle>>> scenes = {
        {"soup", test::random_soup(5000, 21)},
        {"quads", test::axis_aligned_quads(10)},
        {"sphere", test::closed_sphere({0, 0, 0}, 1, 3)},
        {"hostile", test::hostile_triangles(22)},
        {"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}},
        {"empty", {}},
    };
    // Identical triangles (identical centroids): builders must still terminate and split.
    scenes.push_back({"identical", std::vector<Triangle>(300, Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})});
    // Sorted along one axis: the lecture's worst case for builds.
    std::vector<Triangle> sorted;
    for (int i = 0; i < 4000; ++i) {
        float x = float(i) * 0.01f;
        sorted.push_back({{x, 0, 0}, {x + 0.005f, 1, 0}, {x, 0, 1}});
    }
    scenes.push_back({"sorted", sorted});
    // Exponentially spaced: tempts SAH into a deep, list-like tree.
    std::vector<Triangle> exponential;
    for (int i = 0; i < 2000; ++i) {
        float x = std::pow(1.02f, float(i));
        exponential.push_back({{x, 0, 0}, {x * 1.001f, 1e-3f, 0}, {x, 0, 1e-3f}});
    }
    scenes.push_back({"exponential", exponential});
    for (const auto& [name, tris] : scenes)
        for (const char* builder : builders)
            for (int leaf_size : {1, 2, 4, 8, 16}) {
                SCOPED_TRACE(name + " " + builder + " leaf " + std::to_string(leaf_size));
                BuildOptions options;
                options.builder = builder;
                options.leaf_size = leaf_size;
                Bvh bvh(tris, options);
                test::check_structure(bvh, tris, leaf_size, std::string(builder).find("sah") != std::string::npos);
            }
}

TEST(BvhStructure, NodesAre32Bytes) {
    EXPECT_EQ(sizeof(BvhNode), 32u);
    EXPECT_EQ(alignof(BvhNode), 32u);
}

TEST(BvhStructure, SahBuildersBeatMedianOnCost) {
    auto tris = test::random_soup(20000, 23);
    auto cost = [&](const char* builder) {
        BuildOptions o;
        o.builder = builder;
        return Bvh(tris, o).stats().sah_cost;
    };
    const double sweep = cost("sweep-sah"), binned = cost("binned-sah");
    EXPECT_LT(sweep, cost("median-alternate"));
    EXPECT_LT(binned, cost("median-alternate"));
    // Binned SAH approximates the full sweep closely.
    EXPECT_LT(binned, sweep * 1.05);
}

TEST(BvhStructure, BuildIsDeterministicAcrossThreadCounts) {
    auto tris = test::random_soup(50000, 24);
    BuildOptions one;
    one.threads = 1;
    BuildOptions all;
    all.threads = 0;
    Bvh a(tris, one), b(tris, all);
    ASSERT_EQ(a.nodes().size(), b.nodes().size());
    EXPECT_EQ(0, std::memcmp(a.nodes().data(), b.nodes().data(), a.nodes().size() * sizeof(BvhNode)));
    EXPECT_EQ(a.prim_ids(), b.prim_ids());
}

TEST(BvhStructure, RejectsBadOptions) {
    std::vector<Triangle> tris = test::random_soup(10, 25);
    BuildOptions o;
    o.builder = "nope";
    EXPECT_THROW(Bvh(tris, o), InvalidArgument);
    o = {};
    o.leaf_size = 0;
    EXPECT_THROW(Bvh(tris, o), InvalidArgument);
    o = {};
    o.bins = 1;
    EXPECT_THROW(Bvh(tris, o), InvalidArgument);
}

}  // namespace
}  // namespace boxwood
