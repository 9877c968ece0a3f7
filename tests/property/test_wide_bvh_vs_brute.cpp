// The wide BVH (width 4 and 8) with every node-test ISA this CPU has (scalar, avx2, avx512),
// closest hit, counted hit and any hit, against brute force ray by ray on every accel case;
// plus the collapse's structure: leaves made of whole binary leaves, boxes that contain their
// subtrees, stats equal to a recount.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <map>
#include <string>
#include <set>
#include <latch>
#include <thread>
#include <tuple>

#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/bvh/bvh.h"
#include "boxwood/accel/bvh/wide_bvh.h"
#include "boxwood/core/error.h"
#include "accel_cases.h"

namespace boxwood {
namespace {

const std::vector<test::AccelCase>& cases() { return test::accel_cases(); }

template <int W>
BBox child_box(const WideNode<W>& n, int i) {
    return {{n.bounds[0][i], n.bounds[1][i], n.bounds[2][i]}, {n.bounds[3][i], n.bounds[4][i], n.bounds[5][i]}};
}

/// Checks the wide tree against the binary tree built with the same options.
template <int W>
void check_wide_tree(const WideBvh& wide, const Bvh& binary) {
    ASSERT_EQ(wide.width(), W);
    // Same triangles in the same leaf order. Block leaves are the wide tree's only copy of the
    // triangles; the binary tree's leaf-order copy stands in for them here.
    ASSERT_EQ(wide.prim_ids(), binary.prim_ids());
    if (!wide.prim_ids().empty()) {
        EXPECT_EQ(wide.triangles().empty(), wide.block_leaves());
    }
    const LeafTriangles& tris = wide.block_leaves() ? binary.triangles() : wide.triangles();
    // Leaves in depth-first slot order hold consecutive runs of the leaf order; a node's leaves'
    // blocks follow it (WideBvh::node()).
    std::uint32_t next_first = 0;
    constexpr std::uint32_t node_units = sizeof(WideNode<W>) / WideBvh::unit_bytes,
                            block_units = sizeof(TriBlock4) / WideBvh::unit_bytes;
    const std::uint64_t units = wide.storage_bytes() / WideBvh::unit_bytes;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> bin_leaves, wide_leaves;
    for (std::size_t i = 0; i < binary.nodes().size(); ++i) {
        const BvhNode& n = binary.nodes()[i];
        if (n.is_leaf()) bin_leaves.push_back({n.index, n.count()});
    }
    const AccelStats st = wide.stats();
    const bool spatial = st.builder == "sbvh";
    EXPECT_EQ(st.references, binary.stats().references);
    EXPECT_EQ(st.degenerate, binary.stats().degenerate);  // the wide build keeps the same triangles
    if (binary.nodes().empty()) {
        EXPECT_EQ(wide.node_count(), 0u);
        EXPECT_EQ(st.nodes, 0u);
        return;
    }
    ASSERT_GT(wide.node_count(), 0u);
    auto nodes = [&](std::uint32_t ref) -> const WideNode<W>& { return wide.node<W>(ref); };
    std::uint64_t inner = 0, leaves = 0, depth_max = 0, blocks_seen = 0;
    std::map<std::uint32_t, int> seen;
    // SAH cost recounted (DESIGN.md s.3): 1 for the root, each child's area relative to the
    // root's (the union of its children) times its triangles (leaf) or 1 (node).
    BBox root_box;
    for (int i = 0; i < W; ++i)
        if (!nodes(0).is_empty(i)) root_box.extend(child_box(nodes(0), i));
    const double root_area = root_box.surface_area();
    auto rel = [&](const BBox& b) { return root_area > 0.0 ? b.surface_area() / root_area : 1.0; };
    double sah = 1.0;
    // (node, depth)
    std::function<void(std::uint32_t, std::uint64_t)> visit = [&](std::uint32_t ni, std::uint64_t depth) {
        ASSERT_LE(std::uint64_t(ni) + node_units, units);
        seen[ni]++;
        inner++;
        depth_max = std::max(depth_max, depth);
        const WideNode<W>& n = nodes(ni);
        std::uint32_t next_block = ni + node_units;
        int used = 0;
        bool empty_seen = false;
        for (int i = 0; i < W; ++i) {
            if (n.is_empty(i)) {
                empty_seen = true;
                EXPECT_TRUE(child_box(n, i).is_empty());
                continue;
            }
            EXPECT_FALSE(empty_seen) << "empty slots must come last";
            used++;
            const BBox box = child_box(n, i);
            sah += rel(box) * (n.is_leaf(i) ? double(n.count[i]) : 1.0);
            if (n.is_leaf(i)) {
                leaves++;
                depth_max = std::max(depth_max, depth + 1);
                std::uint32_t first = n.child[i];
                if (wide.block_leaves()) {  // the leaf's blocks hold its triangles in order, then padding
                    const std::uint32_t nblocks = (n.count[i] + 3) / 4;
                    ASSERT_LE(std::uint64_t(n.child[i]) + nblocks * block_units, units);
                    const TriBlock4* blocks = wide.leaf_blocks(n.child[i]);
                    EXPECT_EQ(n.child[i], next_block);
                    first = next_first;
                    next_first += n.count[i];
                    next_block += nblocks * block_units;
                    blocks_seen += nblocks;
                    for (std::uint32_t k = 0; k < nblocks * 4; ++k) {
                        const TriBlock4& b = blocks[k / 4];
                        const int lane = int(k % 4);
                        if (k >= n.count[i]) {  // padding: no triangle, zero coordinates (det 0)
                            EXPECT_EQ(b.prim[lane], invalid_prim);
                            for (int row = 0; row < 9; ++row) EXPECT_EQ(b.p[row][lane], 0.0f);
                            continue;
                        }
                        ASSERT_LT(first + k, wide.prim_ids().size());
                        EXPECT_EQ(b.prim[lane], wide.prim_ids()[first + k]);
                        // All nine coordinates: p0, then p1 and p2, or (Moller-Trumbore) the
                        // edges p1 - p0 and p2 - p0.
                        const Triangle& t = tris[first + k];
                        const bool edges = wide.edge_blocks();
                        const Vec3 v[3] = {t.p0, edges ? t.p1 - t.p0 : t.p1, edges ? t.p2 - t.p0 : t.p2};
                        for (int row = 0; row < 9; ++row)
                            EXPECT_EQ(b.p[row][lane], v[row / 3][row % 3]) << "row " << row << " lane " << lane;
                    }
                }
                wide_leaves.push_back({first, n.count[i]});
                ASSERT_LE(std::uint64_t(first) + n.count[i], tris.size());
                for (std::uint32_t t = first; t < first + n.count[i]; ++t) {
                    // sbvh leaves bound parts of triangles (clipped references): they must meet them.
                    const BBox tb = tris[t].bounds();
                    if (spatial) EXPECT_FALSE((BBox{max(tb.lo, box.lo), min(tb.hi, box.hi)}.is_empty()));
                    else EXPECT_TRUE(box.contains(tb));
                }
            } else {
                ASSERT_LE(std::uint64_t(n.child[i]) + node_units, units);
                const WideNode<W>& c = nodes(n.child[i]);
                for (int j = 0; j < W; ++j) {
                    if (!c.is_empty(j)) {
                        EXPECT_TRUE(box.contains(child_box(c, j)));
                    }
                }
                visit(n.child[i], depth + 1);
            }
        }
        if (ni != 0 || !binary.nodes()[0].is_leaf()) {
            EXPECT_GE(used, 2);
        }
    };
    visit(0, 0);
    EXPECT_EQ(seen.size(), wide.node_count());
    for (const auto& [ref, times] : seen) EXPECT_EQ(times, 1) << "node " << ref;
    EXPECT_EQ(blocks_seen, wide.block_count());
    // Every wide leaf is one binary leaf, or a run of consecutive binary leaves (a whole binary
    // subtree) of at most 8 triangles; together they cover every triangle once.
    std::sort(bin_leaves.begin(), bin_leaves.end());
    std::sort(wide_leaves.begin(), wide_leaves.end());
    std::set<std::uint32_t> bin_starts, bin_ends;
    for (const auto& [first, count] : bin_leaves) bin_starts.insert(first), bin_ends.insert(first + count);
    std::uint32_t next = 0;
    for (const auto& [first, count] : wide_leaves) {
        EXPECT_EQ(first, next) << "wide leaves must tile the triangles";
        EXPECT_TRUE(bin_starts.count(first) && bin_ends.count(first + count)) << "leaf " << first << "+" << count;
        const bool one_binary_leaf =
            std::binary_search(bin_leaves.begin(), bin_leaves.end(), std::make_pair(first, count));
        EXPECT_TRUE(one_binary_leaf || count <= 8) << "merged leaf of " << count << " triangles";
        next = first + count;
    }
    EXPECT_EQ(next, wide.prim_ids().size());
    EXPECT_EQ(st.nodes, inner + leaves);
    EXPECT_EQ(st.leaves, leaves);
    EXPECT_EQ(st.max_depth, depth_max);
    EXPECT_NEAR(st.sah_cost, sah, 1e-9 * sah);
    EXPECT_EQ(st.width, W);
    EXPECT_EQ(wide.block_leaves(), wide.isa() != SimdIsa::scalar);
    EXPECT_EQ(st.bytes, wide.storage_bytes() + wide.triangles().size() * sizeof(Triangle) + wide.prim_ids().size() * 4);
    // The nodes and blocks, and at most three 16-byte units of padding after each node's blocks.
    const std::size_t packed = wide.node_count() * sizeof(WideNode<W>) + wide.block_count() * sizeof(TriBlock4);
    EXPECT_GE(wide.storage_bytes(), packed);
    EXPECT_LE(wide.storage_bytes(), packed + wide.node_count() * 48);
    // Fewer inner nodes than the binary tree (a wide node replaces up to W - 1 binary ones).
    EXPECT_LE(inner, std::max<std::uint64_t>(1, binary.stats().nodes - binary.stats().leaves));
    // A root leaf gets a wide root above it (one node more); otherwise the wide tree's SAH
    // cost is the binary one's minus the inner nodes it folded away.
    if (!binary.nodes()[0].is_leaf()) {
        EXPECT_LE(st.sah_cost, binary.stats().sah_cost + 1e-9);
    }
}

/// check_wide_tree at the tree's own width.
void check_wide_tree_any_width(const WideBvh& wide, const Bvh& binary) {
    if (wide.width() == 4) {
        check_wide_tree<4>(wide, binary);
    } else {
        check_wide_tree<8>(wide, binary);
    }
}

using Config = std::tuple<int, SimdIsa>;
class WideBvhVsBrute : public ::testing::TestWithParam<Config> {};

TEST_P(WideBvhVsBrute, AgreesRayByRay) {
    auto [width, isa] = GetParam();
    if (!simd_isa_supported(isa)) GTEST_SKIP() << "this CPU lacks " << to_string(isa);
    for (const char* builder : {"binned-sah", "median-alternate", "sbvh"}) {
        for (int leaf_size : {1, 4}) {
            // sbvh: leaf size 1 only (the most spatial splits), to keep the suite's time; the
            // binary suite runs it at both sizes with every order and kernel.
            if (builder == std::string("sbvh") && leaf_size != 1) continue;
            BuildOptions options;
            options.builder = builder;
            options.width = width;
            options.isa = isa;
            options.leaf_size = leaf_size;
            BuildOptions binary_options = options;
            binary_options.width = 2;
            for (std::size_t ci = 0; ci < cases().size(); ++ci) {
                // Under sanitizers an sbvh build of a real scan takes ~6 s: there only the
                // default configuration (width 8, this CPU's best ISA) runs sbvh on them.
                if (test::sanitized_build && cases()[ci].real_scan && builder == std::string("sbvh") &&
                    !(width == 8 && isa == resolve_simd_isa(SimdIsa::auto_)))
                    continue;
                SCOPED_TRACE(cases()[ci].name + " " + builder + " leaf_size " + std::to_string(leaf_size));
                const std::unique_ptr<Accel> accel = build_accel(cases()[ci].triangles, options);
                const auto* wide = dynamic_cast<const WideBvh*>(accel.get());
                ASSERT_NE(wide, nullptr);
                EXPECT_EQ(wide->isa(), isa);
                EXPECT_EQ(accel->stats().isa, to_string(isa));
                const Bvh binary(cases()[ci].triangles, binary_options);
                EXPECT_EQ(wide->width(), width);
                check_wide_tree_any_width(*wide, binary);
                test::check_against_brute(*accel, ci, options.triangle_test);
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, WideBvhVsBrute,
                         ::testing::Combine(::testing::Values(4, 8),
                                            ::testing::Values(SimdIsa::scalar, SimdIsa::avx2, SimdIsa::avx512)),
                         [](const auto& info) {
                             return "w" + std::to_string(std::get<0>(info.param)) + "_" +
                                    to_string(std::get<1>(info.param));
                         });

TEST(WideBvhVsBruteMollerTrumbore, AgreesOnEveryIsa) {
    for (SimdIsa isa : {SimdIsa::scalar, SimdIsa::avx2, SimdIsa::avx512}) {
        if (!simd_isa_supported(isa)) continue;
        for (int width : {4, 8}) {
            BuildOptions options;
            options.width = width;
            options.isa = isa;
            options.triangle_test = TriangleTest::moller_trumbore;
            for (std::size_t ci = 0; ci < cases().size(); ++ci) {
                if (cases()[ci].all_must_hit || cases()[ci].watertight_only) continue;  // Moller-Trumbore is not watertight
                if (cases()[ci].name == "bunny") continue;  // its MT reference costs ~15 s; the binary suite has it
                SCOPED_TRACE(cases()[ci].name + " w" + std::to_string(width) + " " + to_string(isa));
                const auto accel = build_accel(cases()[ci].triangles, options);
                // The SIMD ISAs' blocks hold edges: check_wide_tree checks them against the triangles.
                const auto* wide = dynamic_cast<const WideBvh*>(accel.get());
                ASSERT_NE(wide, nullptr);
                EXPECT_EQ(wide->edge_blocks(), isa != SimdIsa::scalar);
                BuildOptions binary_options = options;
                binary_options.width = 2;
                const Bvh binary(cases()[ci].triangles, binary_options);
                EXPECT_EQ(wide->width(), width);
                check_wide_tree_any_width(*wide, binary);
                test::check_against_brute(*accel, ci, options.triangle_test);
            }
        }
    }
}

/// Calls fn(options) for every wide-kernel configuration this CPU has: ISA x width x triangle test.
void for_each_kernel_config(const std::function<void(const BuildOptions&)>& fn) {
    for (SimdIsa isa : {SimdIsa::scalar, SimdIsa::avx2, SimdIsa::avx512}) {
        if (!simd_isa_supported(isa)) continue;
        for (int width : {4, 8}) {
            for (TriangleTest test : {TriangleTest::watertight, TriangleTest::moller_trumbore}) {
                BuildOptions options;
                options.width = width;
                options.isa = isa;
                options.triangle_test = test;
                fn(options);
            }
        }
    }
}

std::string config_label(const std::string& case_name, const BuildOptions& o) {
    return case_name + " w" + std::to_string(o.width) + " " + to_string(o.isa) + " " + to_string(o.triangle_test);
}

/// WideBvh::intersect_from / occluded_from (the packet kernels' hand-over to single rays): from
/// the root with an empty closest hit they are intersect / occluded exactly, and they fold a
/// seeded closest hit as keep_closest() does: a tie at t keeps the lower primitive id. Starts at
/// inner nodes: FromAnInnerNodeIsBruteForceOverItsSubtree below, and the packet suite (an empty
/// hand-over fails it).
TEST(WideBvhSubtreeWalk, FromTheRootIsTheKernelAndFoldsTiesToTheLowerId) {
    const auto same = [](const Hit& a, const Hit& b) {
        return std::memcmp(&a, &b, sizeof(Hit)) == 0;
    };
    int checked = 0, folded = 0;
    for_each_kernel_config([&](const BuildOptions& options) {
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            SCOPED_TRACE(config_label(cases()[ci].name, options));
            const auto accel = build_accel(cases()[ci].triangles, options);
            const auto* wide = dynamic_cast<const WideBvh*>(accel.get());
            ASSERT_NE(wide, nullptr);
            if (wide->node_count() == 0) continue;
            for (const Ray& r : cases()[ci].rays) {
                if (!is_valid_ray(r) || r.tmin < 0.0f) continue;  // the hand-over's domain
                const Hit h = wide->intersect(r);
                float best_t = r.tmax;
                Hit hit;
                wide->intersect_from(r, 0, best_t, hit);
                ASSERT_TRUE(same(hit, h));
                ASSERT_EQ(best_t, h.is_hit() ? h.t : r.tmax);
                ASSERT_EQ(wide->occluded_from(r, 0), wide->occluded(r));
                ++checked;
                if (!h.is_hit()) continue;
                // A seed at the same t with a higher id loses; one with id 0 stays (an
                // equal id does not replace it either).
                const Hit higher{h.t, h.prim + 1, 0.25f, 0.25f}, lowest{h.t, 0u, 0.25f, 0.25f};
                best_t = h.t;
                hit = higher;
                wide->intersect_from(r, 0, best_t, hit);
                ASSERT_TRUE(same(hit, h));
                best_t = h.t;
                hit = lowest;
                wide->intersect_from(r, 0, best_t, hit);
                ASSERT_TRUE(same(hit, lowest));
                ++folded;
            }
        }
    });
    EXPECT_GT(checked, 1000);
    EXPECT_GT(folded, 100);
}

/// The primitive ids of every leaf in the subtree of the inner node at `start`, ascending.
template <int W>
std::vector<std::uint32_t> subtree_prims(const WideBvh& wide, std::uint32_t start) {
    std::vector<std::uint32_t> prims, stack{start};
    while (!stack.empty()) {
        const WideNode<W>& n = wide.node<W>(stack.back());
        stack.pop_back();
        for (int i = 0; i < W; ++i) {
            if (n.is_empty(i)) continue;
            if (!n.is_leaf(i)) {
                stack.push_back(n.child[i]);
            } else if (wide.block_leaves()) {
                for (std::uint32_t k = 0; k < n.count[i]; ++k) prims.push_back(wide.leaf_blocks(n.child[i])[k / 4].prim[k % 4]);
            } else {
                for (std::uint32_t k = 0; k < n.count[i]; ++k) prims.push_back(wide.prim_ids()[n.child[i] + k]);
            }
        }
    }
    std::sort(prims.begin(), prims.end());
    return prims;
}

/// The references of every inner node, depth first (the root first).
template <int W>
std::vector<std::uint32_t> inner_refs(const WideBvh& wide) {
    std::vector<std::uint32_t> refs, stack{0};
    while (!stack.empty()) {
        const WideNode<W>& n = wide.node<W>(stack.back());
        refs.push_back(stack.back());
        stack.pop_back();
        for (int i = W - 1; i >= 0; --i)
            if (!n.is_empty(i) && !n.is_leaf(i)) stack.push_back(n.child[i]);
    }
    return refs;
}

/// From an inner node other than the root the subtree walk sees that subtree's triangles and
/// no others: its answers are brute force's over exactly those triangles, bit for bit (the
/// triangles in primitive-id order, so brute force's lowest index is the lowest id). A walk
/// that restarted at the root fails it.
TEST(WideBvhSubtreeWalk, FromAnInnerNodeIsBruteForceOverItsSubtree) {
    int checked = 0, differ_from_root = 0;
    for_each_kernel_config([&](const BuildOptions& options) {
        const int width = options.width;
        const TriangleTest test = options.triangle_test;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            const test::AccelCase& c = cases()[ci];
            // Real scans (brute force over a subtree of tens of thousands of triangles
            // for every ray): the default width and ISA only, and not under sanitizers.
            if (c.real_scan &&
                (test::sanitized_build || width != 8 || options.isa != resolve_simd_isa(SimdIsa::auto_)))
                continue;
            // As in WideBvhVsBruteMollerTrumbore: Moller-Trumbore is not watertight.
            if (test == TriangleTest::moller_trumbore && (c.all_must_hit || c.watertight_only)) continue;
            SCOPED_TRACE(config_label(c.name, options));
            const auto accel = build_accel(c.triangles, options);
            const auto* wide = dynamic_cast<const WideBvh*>(accel.get());
            ASSERT_NE(wide, nullptr);
            // A few inner nodes past the root: the first, the middle and the last in depth-first order.
            if (wide->node_count() < 2) continue;
            const std::vector<std::uint32_t> refs = width == 4 ? inner_refs<4>(*wide) : inner_refs<8>(*wide);
            ASSERT_EQ(refs.size(), wide->node_count());
            const std::size_t n = refs.size();
            for (std::uint32_t start : {refs[1], refs[n / 2], refs[n - 1]}) {
                const std::vector<std::uint32_t> prims =
                    width == 4 ? subtree_prims<4>(*wide, start) : subtree_prims<8>(*wide, start);
                ASSERT_FALSE(prims.empty());
                std::vector<Triangle> subset;
                for (std::uint32_t p : prims) subset.push_back(c.triangles[p]);
                const BruteForce brute(subset, test);
                for (const Ray& r : c.rays) {
                    if (!is_valid_ray(r) || r.tmin < 0.0f) continue;  // the hand-over's domain
                    const Hit want = brute.intersect(r);
                    // Moller-Trumbore's rounding can put a hit where the exact ray passes
                    // beside the triangle's box (teapot_in_stadium, |dir| ~ 6000: 2e-3
                    // outside), which no culling walk sees; a closer hit hides it when
                    // the whole tree answers. The watertight test is checked on every ray.
                    if (test == TriangleTest::moller_trumbore && want.is_hit()) {
                        const Vec3 p = r.org + r.dir * want.t;
                        if (!subset[want.prim].bounds().contains(BBox{p, p})) continue;
                    }
                    float best_t = r.tmax;
                    Hit got;
                    wide->intersect_from(r, start, best_t, got);
                    ASSERT_EQ(got.prim, want.is_hit() ? prims[want.prim] : want.prim);
                    if (want.is_hit()) {
                        ASSERT_EQ(got.t, want.t);
                        ASSERT_EQ(got.u, want.u);
                        ASSERT_EQ(got.v, want.v);
                        ASSERT_EQ(best_t, want.t);
                    }
                    ASSERT_EQ(wide->occluded_from(r, start), brute.occluded(r));
                    differ_from_root += got.prim != wide->intersect(r).prim;
                    ++checked;
                }
            }
        }
    });
    EXPECT_GT(checked, 1000);
    EXPECT_GT(differ_from_root, 100);  // the subtrees' answers are not the whole tree's
}

TEST(WideBvhOptions, DefaultIsWideWithTheFastestIsa) {
    const auto accel = build_accel(cases()[0].triangles, BuildOptions{});
    EXPECT_EQ(accel->stats().width, 8);
    EXPECT_EQ(accel->stats().isa, to_string(resolve_simd_isa(SimdIsa::auto_)));
    BuildOptions recursive;
    recursive.kernel = TraversalKernel::recursive;  // auto width: the binary BVH
    EXPECT_EQ(resolve_bvh_width(recursive), 2);
    EXPECT_EQ(build_accel(cases()[0].triangles, recursive)->stats().width, 2);
}

TEST(WideBvhStats, CallersOnFourThreadsAtOnceAgree) {
    // stats() counts the tree's figures on its first call (not in the build): callers on four
    // threads released together all get the same figures, those of a later call. (That the
    // figures are right, the structure test's own walk checks in check_wide_tree.)
    for (int width : {4, 8}) {
        BuildOptions o;
        o.width = width;
        const WideBvh bvh(cases()[1].triangles, o);
        std::vector<AccelStats> seen(4);
        std::vector<std::thread> threads;
        std::latch start(4);
        for (auto& st : seen) threads.emplace_back([&] {
            start.arrive_and_wait();
            st = bvh.stats();
        });
        for (auto& t : threads) t.join();
        const AccelStats later = bvh.stats();
        EXPECT_GT(later.nodes, 1u);
        EXPECT_GT(later.sah_cost, 0.0);
        for (const AccelStats& st : seen) {
            EXPECT_EQ(st.nodes, later.nodes);
            EXPECT_EQ(st.leaves, later.leaves);
            EXPECT_EQ(st.max_depth, later.max_depth);
            EXPECT_EQ(st.sah_cost, later.sah_cost);
            EXPECT_EQ(st.build_ms, later.build_ms);
        }
    }
}

TEST(WideBvhOptions, BadCombinationsAreRejected) {
    BuildOptions o;
    o.width = 3;
    EXPECT_THROW(o.validate(), InvalidArgument);
    o.width = 8;
    o.kernel = TraversalKernel::recursive;
    EXPECT_THROW(o.validate(), InvalidArgument);
    o.kernel = TraversalKernel::iterative;
    o.order = TraversalOrder::split_axis_sign;
    EXPECT_THROW(o.validate(), InvalidArgument);
    EXPECT_THROW(parse_simd_isa("sse9"), InvalidArgument);
    EXPECT_EQ(parse_simd_isa("avx2"), SimdIsa::avx2);
    EXPECT_EQ(resolve_simd_isa(SimdIsa::scalar), SimdIsa::scalar);
}

}  // namespace
}  // namespace boxwood
