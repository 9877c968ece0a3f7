// The BVH's structure after every build: children inside parents, every non-degenerate
// triangle referenced exactly once, no empty nodes, leaf sizes, and stats equal to a recount.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>

#include "boxwood/accel/bvh/bvh.h"
#include "boxwood/accel/bvh/wide_bvh.h"
#include "boxwood/core/error.h"
#include "boxwood/io/import.h"
#include "bvh_checks.h"
#include "synthetic.h"
#include "test_support.h"

namespace boxwood {
namespace {

const char* builders[] = {"median-alternate", "median-longest", "sweep-sah", "binned-sah", "sbvh"};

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
    // Centroids a few denormal steps apart: the binned builders' scale (bins / extent)
    // overflows to inf, every centroid maps to the first bin, and no bin boundary may be taken
    // for a split (one side would be empty).
    std::vector<Triangle> denormal;
    for (int i = 0; i < 200; ++i) {
        const float x = float(i % 50) * std::numeric_limits<float>::denorm_min();
        denormal.push_back({{x, 0, 0}, {x, 1, 0}, {x, 0, 1}});
    }
    scenes.push_back({"denormal", denormal});
    for (const auto& [name, tris] : scenes)
        for (const char* builder : builders)
            for (int leaf_size : {1, 2, 4, 8, 16}) {
                SCOPED_TRACE(name + " " + builder + " leaf " + std::to_string(leaf_size));
                BuildOptions options;
                options.builder = builder;
                options.leaf_size = leaf_size;
                Bvh bvh(tris, options);
                test::check_structure(bvh, tris, leaf_size, test::is_sah_builder(builder));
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

/// Long thin triangles across the scene among many small ones: where object splits overlap
/// and spatial splits pay (architecture's walls, floors and beams).
std::vector<Triangle> long_triangles_scene(std::size_t small, std::size_t long_count, std::uint32_t seed) {
    std::vector<Triangle> tris = test::random_soup(small, seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (std::size_t i = 0; i < long_count; ++i) {
        const Vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
        const Vec3 d = Vec3{u(rng), u(rng), u(rng)} * 0.01f;
        tris.push_back({a, b, a + d});
    }
    return tris;
}

TEST(BvhStructure, BuildIsDeterministicAcrossThreadCounts) {
    // Parallel binning and subtree tasks must not change the tree: same nodes, same order. The
    // soup is above binned-SAH's parallel binning threshold (2^16 references), the long
    // triangles above sbvh's (2^14).
    auto soup = test::random_soup(70000, 24);
    auto long_tris = long_triangles_scene(30000, 3000, 26);
    for (const char* builder : {"binned-sah", "sbvh"}) {
        const auto& tris = std::string(builder) == "sbvh" ? long_tris : soup;
        BuildOptions one;
        one.builder = builder;
        one.threads = 1;
        const Bvh a(tris, one);
        for (int threads : {2, 3, 0}) {
            SCOPED_TRACE(std::string(builder) + " threads " + std::to_string(threads));
            BuildOptions many = one;
            many.threads = threads;
            const Bvh b(tris, many);
            ASSERT_EQ(a.nodes().size(), b.nodes().size());
            EXPECT_EQ(0, std::memcmp(a.nodes().data(), b.nodes().data(), a.nodes().size() * sizeof(BvhNode)));
            EXPECT_EQ(a.prim_ids(), b.prim_ids());
            // And so the default 8-wide BVH collapsed from it, blocks included.
            if (threads != 2) continue;
            BuildOptions wide_one = one, wide_many = many;
            wide_one.width = wide_many.width = 8;
            const WideBvh wa(tris, wide_one), wb(tris, wide_many);
            ASSERT_EQ(wa.node_count(), wb.node_count());
            ASSERT_EQ(wa.block_count(), wb.block_count());
            ASSERT_EQ(wa.storage_bytes(), wb.storage_bytes());
            EXPECT_EQ(0, std::memcmp(wa.storage(), wb.storage(), wa.storage_bytes()));  // padding included
            // The statistics too (summed over subtrees in a fixed order, not a thread's).
            EXPECT_EQ(wa.stats().sah_cost, wb.stats().sah_cost);
            EXPECT_EQ(wa.stats().nodes, wb.stats().nodes);
            EXPECT_EQ(wa.stats().max_depth, wb.stats().max_depth);
        }
    }
}

/// The wide collapse places nodes and leaves by precomputed offsets, in parallel: the result
/// must be the depth-first layout a one-by-one emission gives (WideBvh::node()). Each node is
/// followed by its leaves' blocks in slot order (SIMD ISAs), then from the next 64-byte line by
/// its inner children, each after the previous one's whole subtree, with no gap but the zeros
/// before a line's end; the scalar ISA's leaves take their triangles in depth-first slot order.
template <int W>
void expect_depth_first(const WideBvh& bvh) {
    constexpr std::uint32_t unit = WideBvh::unit_bytes, node_units = sizeof(WideNode<W>) / unit,
                            block_units = sizeof(TriBlock4) / unit, line_units = 64 / unit;
    const bool blocks = bvh.block_leaves();
    std::uint32_t next_unit = 0, nodes = 0, block_count = 0, next_triangle = 0;
    auto expect_zeros_to_line = [&] {
        for (; next_unit % line_units != 0; ++next_unit)
            for (std::uint32_t b = 0; b < unit; ++b) ASSERT_EQ(bvh.storage()[next_unit * unit + b], 0) << "padding";
    };
    std::function<void(std::uint32_t)> walk = [&](std::uint32_t ref) {
        ASSERT_EQ(ref, next_unit) << "node out of place";
        ASSERT_EQ(ref % line_units, 0u) << "node off a line";
        const WideNode<W>& n = bvh.node<W>(ref);
        ++nodes;
        next_unit += node_units;
        for (int i = 0; i < W; ++i) {
            if (!n.is_leaf(i)) continue;
            if (blocks) {
                ASSERT_EQ(n.child[i], next_unit) << "blocks out of place";
                next_unit += (n.count[i] + 3) / 4 * block_units;
                block_count += (n.count[i] + 3) / 4;
            }
        }
        expect_zeros_to_line();
        for (int i = 0; i < W; ++i) {
            if (n.is_empty(i)) continue;
            if (n.is_leaf(i)) {
                if (!blocks) {
                    ASSERT_EQ(n.child[i], next_triangle) << "leaf out of preorder";
                }
                next_triangle += n.count[i];
            } else {
                walk(n.child[i]);
            }
        }
    };
    walk(0);
    EXPECT_EQ(nodes, bvh.node_count());
    EXPECT_EQ(block_count, bvh.block_count());
    EXPECT_EQ(std::size_t(next_unit) * unit, bvh.storage_bytes());
    EXPECT_EQ(next_triangle, bvh.prim_ids().size());
}

TEST(BvhStructure, WideCollapseIsDepthFirstAtEveryThreadCount) {
    // Above the collapse's task thresholds (8192 binary nodes, subtrees of 4096 triangles).
    const auto soup = test::random_soup(70000, 25);
    for (int width : {4, 8})
        for (SimdIsa isa : {SimdIsa::scalar, SimdIsa::auto_})
            for (int threads : {1, 2}) {
                SCOPED_TRACE("width " + std::to_string(width) + " isa " + to_string(resolve_simd_isa(isa)) +
                             " threads " + std::to_string(threads));
                BuildOptions o;
                o.width = width;
                o.isa = isa;
                o.threads = threads;
                const WideBvh bvh(soup, o);
                if (width == 4) expect_depth_first<4>(bvh);
                else expect_depth_first<8>(bvh);
            }
}

TEST(BvhStructure, WideLayoutOfSmallScenesAndOfTheSbvh) {
    // A root that is one leaf (1 and 4 triangles), a root leaf split into two blocks (5, 8), a
    // few levels (300), and the sbvh's tree (collapsed from the flattened binary tree).
    const auto soup = test::random_soup(300, 28);
    for (std::size_t n : {std::size_t(1), std::size_t(4), std::size_t(5), std::size_t(8), std::size_t(300)})
        for (const char* builder : {"binned-sah", "sbvh"})
            for (int width : {4, 8})
                for (SimdIsa isa : {SimdIsa::scalar, SimdIsa::auto_}) {
                    SCOPED_TRACE(std::to_string(n) + " triangles, " + builder + ", width " + std::to_string(width) +
                                 " isa " + to_string(resolve_simd_isa(isa)));
                    BuildOptions o;
                    o.builder = builder;
                    o.width = width;
                    o.isa = isa;
                    o.leaf_size = 8;  // 5 and 8 triangles: one leaf of two blocks
                    const std::vector<Triangle> tris(soup.begin(), soup.begin() + std::ptrdiff_t(n));
                    const WideBvh bvh(tris, o);
                    ASSERT_GT(bvh.node_count(), 0u);
                    if (width == 4) expect_depth_first<4>(bvh);
                    else expect_depth_first<8>(bvh);
                }
}

TEST(BvhStructure, SbvhBeatsSweepSahWhereTrianglesAreLong) {
    auto cost = [](const std::vector<Triangle>& tris, const char* builder) {
        BuildOptions o;
        o.builder = builder;
        return Bvh(tris, o).stats();
    };
    const auto synthetic = long_triangles_scene(20000, 2000, 27);
    const Scene sibenik = load_scene(test::scene_path("sibenik.obj"));
    for (const auto& [name, tris] : {std::pair{"synthetic", synthetic}, std::pair{"sibenik", sibenik.triangles()}}) {
        SCOPED_TRACE(name);
        const AccelStats sweep = cost(tris, "sweep-sah"), sbvh = cost(tris, "sbvh");
        // When written: synthetic 0.66x, sibenik 0.84x the sweep's cost (binary trees).
        EXPECT_LT(sbvh.sah_cost, 0.95 * sweep.sah_cost);
        const std::uint64_t kept = sbvh.triangles - sbvh.degenerate;
        EXPECT_GT(sbvh.references, kept);
        EXPECT_LE(sbvh.references, std::uint64_t(1.3 * double(kept)));
    }
}

TEST(BvhStructure, SbvhStaysWithinItsReferenceBudget) {
    const auto tris = long_triangles_scene(5000, 1000, 28);
    for (float budget : {1.0f, 1.05f, 1.3f, 2.0f, 4.0f}) {
        SCOPED_TRACE("budget " + std::to_string(budget));
        BuildOptions o;
        o.builder = "sbvh";
        o.sbvh_budget = budget;
        const Bvh bvh(tris, o);
        test::check_structure(bvh, tris, o.leaf_size, true, budget);
        if (budget == 1.0f) {
            EXPECT_EQ(bvh.stats().references, tris.size());
        } else {
            EXPECT_GT(bvh.stats().references, tris.size());
        }
    }
    BuildOptions bad;
    bad.builder = "sbvh";
    for (float budget : {0.99f, 4.01f, std::nanf("")}) {
        bad.sbvh_budget = budget;
        EXPECT_THROW(Bvh(tris, bad), InvalidArgument);
    }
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
