#pragma once
/// \file traverse.h
/// BVH2 traversal kernels, templated on child order, triangle test, any-hit and counting.
/// `iterative` is the fast kernel (fixed stack, early out); `recursive` mirrors the textbook
/// structure and serves as its readable twin. Both return exactly the same hits.
#include <cmath>

#include "../../closest_hit.h"
#include "boxwood/core/check.h"

#include "boxwood/accel/bvh/bvh.h"
#include "builders/build_tree.h"
#include "traverse/ray_box.h"

namespace boxwood::bvh {

/// True when the first child (nodes[index]) should be visited before the second.
template <TraversalOrder Order>
inline bool first_child_first(const BvhNode& parent, const RayBoxPrecomp& r, float t_first, float t_second) {
    if constexpr (Order == TraversalOrder::distance) {
        return t_first <= t_second;
    } else if constexpr (Order == TraversalOrder::split_axis_sign) {
        // The first child holds the smaller centroids on the split axis.
        return r.negative[parent.split_axis()] == 0;
    } else {
        const int axis = parent.centroid_axis();
        return parent.first_child_lower_on_centroid_axis() == (r.negative[axis] == 0);
    }
}

/// Closest-hit state shared by both kernels. The box test's precomputation changes between the
/// halves of a ray with tmin < 0 (forward_half_needed); the closest hit carries over.
template <TriangleTest Test>
struct ClosestHitState {
    const Ray& ray;
    RayBoxPrecomp box_ray;
    TriangleTester<Test> tester;
    float best_t;
    Hit hit;

    explicit ClosestHitState(const Ray& r) : ray(r), box_ray(r), tester(r), best_t(r.tmax) {}
};

/// A ray with tmin < 0 is traversed in two halves (ray_box.h): the backward one from tmin, then
/// the forward one from 0, both testing triangles against the whole [tmin, best_t]. The second
/// is skipped when the first found a hit behind the origin (best_t < 0: nothing at t >= 0 can
/// beat or tie it) or, for an any-hit query, any hit.
template <bool AnyHit>
inline bool forward_half_needed(bool found, float best_t) {
    return !(AnyHit && found) && best_t >= 0.0f;
}

/// Tests triangles [first, first + count) of the leaf order against the ray, updating the
/// closest hit (best_t, hit); with AnyHit returns true at the first hit.
template <TriangleTest Test, bool AnyHit>
[[gnu::always_inline]] inline bool intersect_triangles(const Triangle* tris, const std::uint32_t* prim_ids,
                                                       std::uint32_t first, std::uint32_t count,
                                                       const Ray& ray, const TriangleTester<Test>& tester,
                                                       float& best_t, Hit& hit) {
    for (std::uint32_t i = first; i < first + count; ++i) {
        TriangleHit h;
        if (tester(ray, tris[i], best_t, h)) {
            if constexpr (AnyHit) return true;
            keep_closest(h, prim_ids[i], best_t, hit);
        }
    }
    return false;
}

template <TriangleTest Test, bool AnyHit, bool Count>
inline bool intersect_leaf(const Bvh& bvh, const BvhNode& leaf, ClosestHitState<Test>& s,
                           TraversalCounters* counters) {
    if constexpr (Count) counters->triangles_tested += leaf.count();
    return intersect_triangles<Test, AnyHit>(bvh.triangles().data(), bvh.prim_ids().data(), leaf.index,
                                             leaf.count(), s.ray, s.tester, s.best_t, s.hit);
}

/// The fast kernel: boxes over [box_tmin, closest hit] (box_tmin is ray.tmin, or 0 for the forward
/// half of a ray with tmin < 0). Returns true (AnyHit) on the first hit; fills s.hit (closest
/// hit). Hot state (closest t, hit, counters) lives in locals so it stays in registers.
template <TraversalOrder Order, TriangleTest Test, bool AnyHit, bool Count>
[[gnu::always_inline]] inline bool traverse_iterative(const Bvh& bvh, ClosestHitState<Test>& s, float box_tmin,
                                                      TraversalCounters* counters) {
    const BvhNode* nodes = bvh.nodes().data();
    if (bvh.nodes().empty()) return false;
    const Triangle* tris = bvh.triangles().data();
    const std::uint32_t* prim_ids = bvh.prim_ids().data();
    const RayBoxPrecomp& r = s.box_ray;
    const float tmin = box_tmin;
    float best_t = s.best_t;
    Hit hit = s.hit;
    std::uint64_t visited = 0, tested = 0;
    float t_root;
    if (!intersect_box(nodes[0], r, tmin, best_t, t_root)) return false;

    struct Entry {
        std::uint32_t node;
        float t_entry;
    };
    Entry stack[max_tree_depth + 1];  // one pushed sibling per level at most
    int top = 0;
    std::uint32_t current = 0;
    bool found = false;
    for (;;) {
        const BvhNode& node = nodes[current];
        if constexpr (Count) visited++;
        if (!node.is_leaf()) {
            // Test both children; descend into the nearer (by policy), push the other.
            const std::uint32_t a = node.index, b = node.index + 1;
            float ta, tb;
            const bool hit_a = intersect_box(nodes[a], r, tmin, best_t, ta);
            const bool hit_b = intersect_box(nodes[b], r, tmin, best_t, tb);
            // Branches, not selects: a predicted branch lets the CPU start loading the next node
            // before the box tests finish, where a cmov chains that load to them (bunny, primary
            // rays, one thread: 4.9 Mrays/s with selects, 7.4 with branches).
            if (hit_a && hit_b) {
                if (first_child_first<Order>(node, r, ta, tb)) {
                    stack[top++] = Entry{b, tb};
                    current = a;
                } else {
                    stack[top++] = Entry{a, ta};
                    current = b;
                }
                BOXWOOD_DCHECK(top <= max_tree_depth);
                continue;
            }
            if (hit_a) {
                current = a;
                continue;
            }
            if (hit_b) {
                current = b;
                continue;
            }
        } else {
            if constexpr (Count) tested += node.count();
            if (intersect_triangles<Test, AnyHit>(tris, prim_ids, node.index, node.count(), s.ray, s.tester,
                                                  best_t, hit)) {
                found = true;
                break;
            }
        }
        // Pop, skipping nodes that start beyond the closest hit found since they were pushed.
        while (top > 0 && stack[top - 1].t_entry > best_t) --top;
        if (top == 0) break;
        current = stack[--top].node;
    }
    s.best_t = best_t;
    s.hit = hit;
    if constexpr (Count) {
        counters->nodes_visited += visited;
        counters->triangles_tested += tested;
    }
    return found;
}

/// The textbook recursive kernel: visit(node) tests the node's box, then its triangles or
/// its children in the chosen order.
template <TraversalOrder Order, TriangleTest Test, bool AnyHit, bool Count>
bool visit_recursive(const Bvh& bvh, std::uint32_t index, ClosestHitState<Test>& s, float box_tmin,
                     TraversalCounters* counters) {
    const BvhNode& node = bvh.nodes()[index];
    if constexpr (Count) counters->nodes_visited++;
    if (node.is_leaf()) return intersect_leaf<Test, AnyHit, Count>(bvh, node, s, counters);
    const auto& nodes = bvh.nodes();
    float ta, tb;
    const bool hit_a = intersect_box(nodes[node.index], s.box_ray, box_tmin, s.best_t, ta);
    const bool hit_b = intersect_box(nodes[node.index + 1], s.box_ray, box_tmin, s.best_t, tb);
    const bool a_first = !hit_b || (hit_a && first_child_first<Order>(node, s.box_ray, ta, tb));
    const std::uint32_t near_child = a_first ? node.index : node.index + 1;
    const std::uint32_t far_child = a_first ? node.index + 1 : node.index;
    const bool hit_near = a_first ? hit_a : hit_b, hit_far = a_first ? hit_b : hit_a;
    const float t_far = a_first ? tb : ta;
    if (hit_near && visit_recursive<Order, Test, AnyHit, Count>(bvh, near_child, s, box_tmin, counters)) return true;
    // Early out: the far child is skipped if it starts beyond the closest hit so far.
    if (hit_far && t_far <= s.best_t)
        return visit_recursive<Order, Test, AnyHit, Count>(bvh, far_child, s, box_tmin, counters);
    return false;
}

template <TraversalOrder Order, TriangleTest Test, bool AnyHit, bool Count>
bool traverse_recursive(const Bvh& bvh, ClosestHitState<Test>& s, float box_tmin, TraversalCounters* counters) {
    const auto& nodes = bvh.nodes();
    if (nodes.empty()) return false;
    float t_root;
    if (!intersect_box(nodes[0], s.box_ray, box_tmin, s.best_t, t_root)) return false;
    return visit_recursive<Order, Test, AnyHit, Count>(bvh, 0, s, box_tmin, counters);
}

}  // namespace boxwood::bvh
