// kD-tree traversal: front to back with a stack of far children (the classic sequential scheme),
// on conservative ray intervals (ray_interval.h). A triangle referenced by
// several leaves is simply tested again where met (no mailbox): a retest returns the identical
// hit, which the lowest-id tie rule leaves unchanged. A hit found in a leaf may lie beyond that
// leaf; it is kept, and the traversal goes on until every remaining cell starts beyond the
// closest hit by the cutoff margin, so the result is exactly brute force's (ties included).
#include "boxwood/accel/kdtree/kdtree.h"

#include <algorithm>

#include "../closest_hit.h"
#include "../ray_interval.h"
#include "boxwood/core/check.h"

namespace boxwood {

template <TriangleTest Test, bool AnyHit, bool Count>
bool KdTree::traverse(const Ray& ray, Hit& hit, TraversalCounters* counters) const {
    using interval::starts_after;
    if (nodes_.empty() || !is_valid_ray(ray)) return false;
    const interval::IntervalRay r(ray);
    float t0 = ray.tmin, t1 = ray.tmax;
    if (!(t0 <= t1) || !interval::clip_to_box(bounds_, r, t0, t1)) return false;
    const TriangleTester<Test> tester(ray);
    const KdNode* nodes = nodes_.data();
    const std::uint32_t* refs = references_.data();
    const Triangle* tris = triangles_.data();
    const std::uint32_t* prim_ids = prim_ids_.data();
    float best_t = ray.tmax;
    std::uint64_t visited = 0, tested = 0;

    struct Entry {
        std::uint32_t node;
        float t0, t1;
    };
    Entry stack[66];  // at most one far child pushed per level; depth <= 64
    int top = 0;
    std::uint32_t current = 0;
    bool found = false;
    for (;;) {
        bool at_leaf = true;
        KdNode node = nodes[current];
        for (;;) {
            if constexpr (Count) visited++;
            if (node.is_leaf()) break;
            const int a = node.axis();
            const float diff = node.split() - r.org[a];  // exact sign; zero only on the plane
            const float d = r.dir[a];
            const std::uint32_t left = current + 1, right = node.right_child();
            if (d == 0.0f) {
                // Parallel to the plane: the origin's side only; an origin on the plane (the ray
                // lies in it and may touch triangles on either side) visits both, whole range.
                if (diff == 0.0f) {
                    stack[top++] = Entry{right, t0, t1};
                    current = left;
                } else {
                    current = diff > 0.0f ? left : right;
                }
            } else {
                // The ray is on `first`'s side for t < ts and on `second`'s for t > ts, whatever
                // the signs of ts and t (tmin may be negative).
                const std::uint32_t first = d > 0.0f ? left : right, second = d > 0.0f ? right : left;
                float ts_lo, ts_hi;
                interval::plane_distance(diff * r.inv_dir[a], r, a, ts_lo, ts_hi);
                const float first_t1 = std::min(t1, ts_hi);
                const float second_t0 = std::max(t0, ts_lo);
                const bool visit_first = t0 <= first_t1;
                const bool visit_second = second_t0 <= t1 && !starts_after(second_t0, best_t);
                if (visit_first) {
                    if (visit_second) stack[top++] = Entry{second, second_t0, t1};
                    current = first;
                    t1 = first_t1;
                } else if (visit_second) {
                    current = second;
                    t0 = second_t0;
                } else {
                    at_leaf = false;
                    break;
                }
            }
            BOXWOOD_DCHECK(top <= 65);
            node = nodes[current];
        }
        if (at_leaf) {
            const std::uint32_t first = node.first(), end = first + node.count();
            if constexpr (Count) tested += node.count();
            for (std::uint32_t i = first; i < end; ++i) {
                const std::uint32_t index = refs[i];
                TriangleHit h;
                if (!tester(ray, tris[index], best_t, h)) continue;
                if constexpr (AnyHit) {
                    found = true;
                    break;
                } else if (keep_closest(h, prim_ids[index], best_t, hit)) {
                    found = true;
                }
            }
            if (AnyHit && found) break;
        }
        while (top > 0 && starts_after(stack[top - 1].t0, best_t)) --top;
        if (top == 0) break;
        --top;
        current = stack[top].node;
        t0 = stack[top].t0;
        t1 = stack[top].t1;
    }
    if constexpr (Count) {
        counters->nodes_visited += visited;
        counters->triangles_tested += tested;
    }
    return found;
}

Hit KdTree::intersect(const Ray& ray) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) traverse<TriangleTest::watertight, false, false>(ray, hit, nullptr);
    else traverse<TriangleTest::moller_trumbore, false, false>(ray, hit, nullptr);
    return hit;
}

bool KdTree::occluded(const Ray& ray) const {
    Hit hit;
    return test_ == TriangleTest::watertight ? traverse<TriangleTest::watertight, true, false>(ray, hit, nullptr)
                                             : traverse<TriangleTest::moller_trumbore, true, false>(ray, hit, nullptr);
}

Hit KdTree::intersect_counted(const Ray& ray, TraversalCounters& counters) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) traverse<TriangleTest::watertight, false, true>(ray, hit, &counters);
    else traverse<TriangleTest::moller_trumbore, false, true>(ray, hit, &counters);
    return hit;
}

}  // namespace boxwood
