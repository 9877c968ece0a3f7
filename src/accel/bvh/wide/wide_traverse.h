#pragma once
/// \file wide_traverse.h
/// The wide-BVH traversal kernel, templated on width W, the node test (scalar, AVX2, AVX-512),
/// the triangle test, any-hit and counting. Each ISA's translation unit defines
/// BOXWOOD_WIDE_TARGET (empty, or __attribute__((target("avx2"))) ...) before including this
/// header, so the kernel is compiled for that ISA while the rest of the program is not; the
/// node test type is a template argument, so no two ISAs share a symbol.
///
/// Exactness: every node test computes, per child, the entry and the hit mask of intersect_box()
/// in ray_box.h with the same IEEE operations (same conservative reciprocals, same max order for
/// the entry; the 8-wide AVX2 test starts the exit at tmax instead of ending with a min against
/// it, which gives the same mask), so it visits the same boxes as the binary kernel would; a ray
/// with tmin < 0 is walked in the same two halves as in the binary kernel (forward_half_needed);
/// leaves use the binary kernel's scalar triangle loop, or (SIMD node tests) the 4-lane twins of the scalar triangle tests in
/// leaf_simd4.h, bit-identical per lane (ties to the lowest primitive id either way); a pushed
/// child is skipped only when its entry is > the closest hit, as in the binary kernel.
#include <cstdint>
#include <type_traits>
#include <utility>

#include "boxwood/accel/bvh/wide_bvh.h"
#include "boxwood/core/check.h"
#include "wide/prefetch_child.h"
#include "wide/wide_kernels.h"
#include "builders/build_tree.h"
#include "traverse/ray_box.h"
#include "traverse/traverse.h"

#ifndef BOXWOOD_WIDE_TARGET
#error "define BOXWOOD_WIDE_TARGET (the ISA's target attribute, or empty) before including wide_traverse.h"
#endif

namespace boxwood::bvh {

/// The per-ray constants every node test starts from: RayBoxPrecomp plus, per axis, which
/// row of WideNode::bounds holds the near and the far plane.
struct WideRayBase {
    RayBoxPrecomp box;
    int near_row[3], far_row[3];
    [[gnu::always_inline]] WideRayBase(const Ray& ray, RayHalf half) : box(ray, half) {
        for (int a = 0; a < 3; ++a) {
            near_row[a] = box.negative[a] ? a + 3 : a;
            far_row[a] = box.negative[a] ? a : a + 3;
        }
    }
};

/// The reference node test: intersect_box() on each child in turn.
template <int W>
struct ScalarNodeTest {
    static constexpr bool block_leaves = false;  ///< leaves reference triangles(), tested one by one
    template <TriangleTest Test>
    struct RayData {
        WideRayBase base;
        RayData(const WideRayBase& b, const Ray&, const TriangleTester<Test>&) : base(b) {}
    };
    /// Bit i set when child i's box is hit within [tmin, tmax]; t_entry[i] its entry.
    template <int Octant, class RD>
    [[gnu::always_inline]] static inline unsigned test(const WideNode<W>& node, const RD& rd, float tmin,
                                                      float tmax, float* t_entry) {
        const RayBoxPrecomp& r = rd.base.box;
        unsigned mask = 0;
        for (int i = 0; i < W; ++i) {
            float t0 = tmin, t1 = infinity;
            for (int a = 0; a < 3; ++a) {
                const float t_near = (node.bounds[rd.base.near_row[a]][i] - r.org[a]) * r.inv_dir_near[a];
                const float t_far = (node.bounds[rd.base.far_row[a]][i] - r.org[a]) * r.inv_dir_far[a];
                t0 = t_near > t0 ? t_near : t0;
                t1 = t_far < t1 ? t_far : t1;
            }
            t1 = tmax < t1 ? tmax : t1;
            t_entry[i] = t0;
            mask |= unsigned(t0 <= t1) << i;
        }
        return mask;
    }
};

/// Node tests with a compile-time copy per direction octant (test<Octant>, Octant >= 0).
template <class NodeTest>
inline constexpr bool octant_kernels = requires { requires NodeTest::octant_kernels; };

template <int W, class NodeTest, TriangleTest Test>
struct WideKernels {
    /// The node test's per-ray data, with the SIMD leaves' per-ray constants for Test.
    using RayData = typename NodeTest::template RayData<Test>;
    struct Entry {
        std::uint32_t ref;    ///< node reference (count == 0), else the leaf's first triangle or block
        std::uint32_t count;  ///< 0 for an inner node, else the leaf's triangle count
        float t_entry;
    };
    /// An any-hit walk's entry: no entry distance, as nothing culls its pops (the walk ends at
    /// the first hit, and until then every pushed entry starts within [tmin, tmax]).
    struct AnyHitEntry {
        std::uint32_t ref;
        std::uint32_t count;
    };
    template <bool AnyHit>
    using StackEntry = std::conditional_t<AnyHit, AnyHitEntry, Entry>;
    template <bool AnyHit>
    [[gnu::always_inline]] static StackEntry<AnyHit> make_entry(std::uint32_t ref, std::uint32_t count, float t) {
        if constexpr (AnyHit) return {ref, count};
        else return {ref, count, t};
    }
    /// True when a popped entry starts beyond the closest hit found since its push.
    template <bool AnyHit>
    [[gnu::always_inline]] static bool culled(const StackEntry<AnyHit>& e, float best_t) {
        if constexpr (AnyHit) return false;
        else return e.t_entry > best_t;
    }

    /// A leaf's `count` triangles at `ref` (a triangle index, or its first block's reference with
    /// NodeTest::block_leaves): the node test's SIMD triangle test on blocks where it has one
    /// (leaf_simd4.h), else the scalar loop of the binary kernel.
    template <bool AnyHit>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool test_leaf(
        const WideBvh& bvh, std::uint32_t ref, std::uint32_t count, const Ray& ray, const RayData& rd,
        const TriangleTester<Test>& tester, float& best_t, Hit& hit) {
        if constexpr (NodeTest::block_leaves) {
            return NodeTest::template leaf<AnyHit>(bvh.leaf_blocks(ref), count, ray, tester, rd, best_t, hit);
        } else {
            return intersect_triangles<Test, AnyHit>(bvh.triangles().data(), bvh.prim_ids().data(), ref, count, ray,
                                                     tester, best_t, hit);
        }
    }

    /// One traversal of the tree (of the subtree of the inner node at reference `start`) with the
    /// node test's ray data `rd` (one half of the ray, see ray_box.h) over [box_tmin, best_t],
    /// updating the closest hit (best_t, hit). Octant >= 0: the ray's direction signs (bit a:
    /// negative on axis a), fixed at compile time for node tests that take it (octant_kernels);
    /// -1: read from rd.
    template <bool AnyHit, bool Count, int Octant = -1>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool walk(const WideBvh& bvh, const Ray& ray,
                                                                      const RayData& rd,
                                                                      const TriangleTester<Test>& tester,
                                                                      float box_tmin, float& best_t_io, Hit& hit_io,
                                                                      TraversalCounters* counters,
                                                                      std::uint32_t start = 0) {
        const float tmin = box_tmin;
        float best_t = best_t_io;  // locals, so the hot state stays in registers
        Hit hit = hit_io;
        std::uint64_t visited = 0, tested = 0;
        bool found = false;

        StackEntry<AnyHit> stack[(W - 1) * max_tree_depth + W];
        int top = 0;
        std::uint32_t current = start;
        for (;;) {
            const WideNode<W>& node = bvh.template node<W>(current);
            // The child and count line (W = 8; at W = 4 it is the last bounds line) is read only
            // after the box test: request it with the bounds' lines rather than after them.
            __builtin_prefetch(&node.child[0]);
            if constexpr (Count) visited++;
            alignas(64) float t_entry[W];
            unsigned mask = NodeTest::template test<Octant>(node, rd, tmin, best_t, t_entry);
            std::uint32_t leaf_ref = 0, leaf_count = 0;
            // Push child i (its entry t) and request its lines, so they arrive while the nearer
            // subtree is walked.
            auto push = [&](int i, float t) {
                stack[top++] = make_entry<AnyHit>(node.child[i], node.count[i], t);
                prefetch_child<W>(bvh, node.child[i], node.count[i], NodeTest::block_leaves);
            };
            if (mask != 0) {
                int first;
                if ((mask & (mask - 1)) == 0) {
                    first = __builtin_ctz(mask);
                } else if constexpr (AnyHit) {
                    // Any hit: the hit children in reverse slot order, the last slot first, with
                    // no sort (Embree's any-hit order too). Slots follow the binary tree, whose
                    // left side is the lower one on the split axis, so this visits the upper side
                    // of each split first. Against the old order (deepest entry inside
                    // [tmin, tmax] first) it was faster on the surface-to-light shadow rays of
                    // every shared scene of 50k triangles or more but the terrain (0.98x); of the
                    // other orders tried on the diorama, the bunny and Sibenik (farthest, nearest,
                    // largest or smallest box first), none was ahead on all three
                    // (performance.md, part 17).
                    for (unsigned m = mask;;) {
                        const int i = __builtin_ctz(m);
                        m &= m - 1;
                        if (m == 0) {
                            first = i;
                            break;
                        }
                        push(i, 0.0f);  // any-hit entries carry no t
                    }
                    BOXWOOD_DCHECK(top <= int(sizeof stack / sizeof stack[0]));
                } else if (__builtin_popcount(mask) == 2) {
                    // Closest hit, the common case of two: the nearer entry first, so the closest
                    // hit culls the other early; push the other (the later child on ties).
                    int now = __builtin_ctz(mask), later = __builtin_ctz(mask & (mask - 1));
                    if (t_entry[later] < t_entry[now]) std::swap(now, later);
                    push(later, t_entry[later]);
                    first = now;
                } else {
                    // Several children hit: sort them nearest entry first (stable on ties), push
                    // all but the first (the last first, so the first pops next).
                    int idx[W];
                    float tv[W];
                    int n = 0;
                    for (unsigned m = mask; m != 0; m &= m - 1) {
                        const int i = __builtin_ctz(m);
                        int k = n++;
                        while (k > 0 && t_entry[i] < tv[k - 1]) {
                            tv[k] = tv[k - 1];
                            idx[k] = idx[k - 1];
                            --k;
                        }
                        tv[k] = t_entry[i];
                        idx[k] = i;
                    }
                    for (int k = n - 1; k > 0; --k) {
                        push(idx[k], tv[k]);
                    }
                    BOXWOOD_DCHECK(top <= int(sizeof stack / sizeof stack[0]));
                    first = idx[0];
                }
                if (node.count[first] == 0) {
                    current = node.child[first];
                    continue;
                }
                leaf_ref = node.child[first];
                leaf_count = node.count[first];
            }
            if (leaf_count == 0) {
                // No leaf from this node: pop on to the next inner node without entering the
                // leaf loop below, around which gcc saves the node test's registers. (This loop
                // and the leaf loop's pop are kept apart on purpose: one shared pop helper cost
                // the bunny's diffuse rays 1.7% more instructions.)
                bool inner = false;
                while (top > 0) {
                    const auto* e = &stack[--top];
                    if (culled<AnyHit>(*e, best_t)) continue;
                    leaf_ref = e->ref;
                    leaf_count = e->count;
                    inner = leaf_count == 0;
                    break;
                }
                if (inner) {
                    current = leaf_ref;
                    continue;
                }
                if (leaf_count == 0) break;  // the stack is empty
            }
            // Test the leaf (if the node gave one), then pop until the next inner node, skipping
            // entries that start beyond the closest hit found since their push and testing leaves
            // in place. One call site of test_leaf per walk keeps each octant's copy small.
            bool next = false;
            for (;;) {
                if (leaf_count != 0) {
                    if constexpr (Count) tested += leaf_count;
                    if (test_leaf<AnyHit>(bvh, leaf_ref, leaf_count, ray, rd, tester, best_t, hit)) {
                        found = true;
                        break;
                    }
                }
                if (top == 0) break;
                // The entry's fields read in place (a copy of the struct went through a stack
                // temporary, a store and reload on every pop).
                const auto* e = &stack[--top];
                leaf_count = 0;
                if (culled<AnyHit>(*e, best_t)) continue;
                leaf_ref = e->ref;
                leaf_count = e->count;
                if (leaf_count == 0) {
                    current = leaf_ref;
                    next = true;
                    break;
                }
            }
            if (!next) break;
        }
        best_t_io = best_t;
        hit_io = hit;
        if constexpr (Count) {
            counters->nodes_visited += visited;
            counters->triangles_tested += tested;
        }
        return found;
    }

    /// One half of a ray with tmin < 0, out of line: a single extra copy of the walk per kernel,
    /// so the common path in run() stays as small (and as inlined) as it was.
    template <bool AnyHit, bool Count>
    [[gnu::noinline]] BOXWOOD_WIDE_TARGET static bool walk_half(const WideBvh& bvh, const Ray& ray, RayHalf half,
                                                               float box_tmin, const TriangleTester<Test>& tester,
                                                               float& best_t, Hit& hit, TraversalCounters* counters) {
        const WideRayBase base(ray, half);
        const RayData rd(base, ray, tester);
        return walk<AnyHit, Count>(bvh, ray, rd, tester, box_tmin, best_t, hit, counters);
    }

    template <bool AnyHit, bool Count>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool run(const WideBvh& bvh, const Ray& ray, Hit& hit_out,
                                                                     TraversalCounters* counters) {
        if (!is_valid_ray(ray) || bvh.node_count() == 0) return false;
        const TriangleTester<Test> tester(ray);
        float best_t = ray.tmax;
        Hit hit;
        bool found;
        if (!(ray.tmin < 0.0f)) [[likely]] {  // nearly every ray: one forward walk
            const WideRayBase base(ray, RayHalf::forward);
            const RayData rd(base, ray, tester);
            if constexpr (octant_kernels<NodeTest> && !Count) {
                // One copy of the walk per direction octant: the node test then reads each
                // axis's near and far planes from fixed rows, with no blend. Random directions
                // mispredict this dispatch; taken on the direction's sign bits, it resolves
                // without waiting for the reciprocals (bunny diffuse rays, 1 thread: +4%).
                const unsigned octant = direction_octant(ray);
                BOXWOOD_DCHECK(octant == base.box.octant());
                switch (octant) {
                    case 0: found = walk<AnyHit, Count, 0>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                    case 1: found = walk<AnyHit, Count, 1>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                    case 2: found = walk<AnyHit, Count, 2>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                    case 3: found = walk<AnyHit, Count, 3>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                    case 4: found = walk<AnyHit, Count, 4>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                    case 5: found = walk<AnyHit, Count, 5>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                    case 6: found = walk<AnyHit, Count, 6>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                    default: found = walk<AnyHit, Count, 7>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters); break;
                }
            } else {
                found = walk<AnyHit, Count>(bvh, ray, rd, tester, ray.tmin, best_t, hit, counters);
            }
        } else {
            // tmin < 0: the backward half, then the forward half from 0 (ray_box.h, traverse.h).
            found = walk_half<AnyHit, Count>(bvh, ray, RayHalf::backward, ray.tmin, tester, best_t, hit, counters);
            if (forward_half_needed<AnyHit>(found, best_t))
                found = walk_half<AnyHit, Count>(bvh, ray, RayHalf::forward, 0.0f, tester, best_t, hit, counters) ||
                        found;
        }
        hit_out = hit;
        return found;
    }

    BOXWOOD_WIDE_TARGET static Hit intersect(const WideBvh& b, const Ray& ray) {
        Hit h;
        run<false, false>(b, ray, h, nullptr);
        return h;
    }
    BOXWOOD_WIDE_TARGET static bool occluded(const WideBvh& b, const Ray& ray) {
        Hit h;
        return run<true, false>(b, ray, h, nullptr);
    }
    BOXWOOD_WIDE_TARGET static Hit counted(const WideBvh& b, const Ray& ray, TraversalCounters& c) {
        Hit h;
        run<false, true>(b, ray, h, &c);
        return h;
    }
    /// One forward walk of the subtree at inner node reference `node` (WideBvh::intersect_from),
    /// with the directions read from the ray data (the blended copy, not an octant's): the packet
    /// kernels' rays have tmin >= 0 and pass is_valid_ray().
    template <bool AnyHit>
    [[gnu::always_inline]] BOXWOOD_WIDE_TARGET static inline bool run_from(const WideBvh& bvh, const Ray& ray,
                                                                          std::uint32_t node, float& best_t,
                                                                          Hit& hit) {
        BOXWOOD_DCHECK(is_valid_ray(ray) && !(ray.tmin < 0.0f) && node % (64 / WideBvh::unit_bytes) == 0 &&
                       std::size_t(node) * WideBvh::unit_bytes + sizeof(WideNode<W>) <= bvh.storage_bytes());
        const TriangleTester<Test> tester(ray);
        const WideRayBase base(ray, RayHalf::forward);
        const RayData rd(base, ray, tester);
        return walk<AnyHit, false>(bvh, ray, rd, tester, ray.tmin, best_t, hit, nullptr, node);
    }
    BOXWOOD_WIDE_TARGET static void intersect_from(const WideBvh& b, const Ray& ray, std::uint32_t node, float& best_t,
                                                   Hit& hit) {
        run_from<false>(b, ray, node, best_t, hit);
    }
    BOXWOOD_WIDE_TARGET static bool occluded_from(const WideBvh& b, const Ray& ray, std::uint32_t node) {
        float best_t = ray.tmax;
        Hit h;
        return run_from<true>(b, ray, node, best_t, h);
    }
    static WideBvh::KernelSet set() { return {&intersect, &occluded, &counted, &intersect_from, &occluded_from}; }
};

/// The kernels of one node test for width 4 or 8 and either triangle test.
template <template <int> class NodeTest>
WideBvh::KernelSet select_wide_kernels(int width, TriangleTest test) {
    if (width == 4)
        return test == TriangleTest::watertight ? WideKernels<4, NodeTest<4>, TriangleTest::watertight>::set()
                                                : WideKernels<4, NodeTest<4>, TriangleTest::moller_trumbore>::set();
    return test == TriangleTest::watertight ? WideKernels<8, NodeTest<8>, TriangleTest::watertight>::set()
                                            : WideKernels<8, NodeTest<8>, TriangleTest::moller_trumbore>::set();
}

}  // namespace boxwood::bvh
