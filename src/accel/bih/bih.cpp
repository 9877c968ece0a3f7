// Bounding interval hierarchy (Wachter and Keller, "Instant ray tracing: the bounding interval
// hierarchy", EGSR 2006). Build: the candidate plane halves a global split box on its longest
// axis (not the node's own bounds); triangles go left or right by their box centres, in place
// as in quicksort; the node stores the left side's maximum and the right side's minimum on the
// axis. When every centre falls on one side, only the split box is halved (no node is made).
// Traversal: front to back on conservative ray intervals (ray_interval.h), the same cutoff rule
// as the kD-tree, so hits are exactly brute force's.
#include "boxwood/accel/bih/bih.h"

#include <algorithm>
#include <chrono>

#include "../closest_hit.h"
#include "../ray_interval.h"
#include "boxwood/core/check.h"
#include "boxwood/core/error.h"

namespace boxwood {

namespace {

double box_area(const BBox& b) {
    const double dx = double(b.hi.x) - b.lo.x, dy = double(b.hi.y) - b.lo.y, dz = double(b.hi.z) - b.lo.z;
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

int longest_axis(const BBox& b) {
    double best = -1.0;
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
        const double e = double(b.hi[a]) - double(b.lo[a]);
        if (e > best) best = e, axis = a;
    }
    return axis;
}

class BihBuilder {
public:
    BihBuilder(const std::vector<Triangle>& tris, int leaf_size, std::vector<BihNode>& nodes, AccelStats& stats)
        : nodes_(nodes), stats_(stats), leaf_size_(std::size_t(leaf_size)) {
        boxes_.reserve(tris.size());
        centers_.reserve(tris.size());
        order_.resize(tris.size());
        for (std::uint32_t i = 0; i < tris.size(); ++i) {
            boxes_.push_back(tris[i].bounds());
            centers_.push_back(boxes_.back().lo * 0.5f + boxes_.back().hi * 0.5f);
            order_[i] = i;
        }
    }

    /// Builds the tree; returns the leaf order (indices into the input triangles).
    std::vector<std::uint32_t> run(const BBox& root) {
        root_area_ = box_area(root);
        stats_.depth_limit = Bih::max_depth;
        nodes_.push_back({});
        build(0, 0, std::uint32_t(order_.size()), root, root, 0);
        return std::move(order_);
    }

private:
    double weight(const BBox& b) const { return root_area_ > 0.0 ? box_area(b) / root_area_ : 0.0; }

    void make_leaf(std::uint32_t index, std::uint32_t begin, std::uint32_t end, const BBox& volume, int depth) {
        nodes_[index] = BihNode{3u | (end - begin) << 2, begin, {0.0f, 0.0f}};
        stats_.leaves++;
        stats_.max_depth = std::max<std::uint64_t>(stats_.max_depth, std::uint64_t(depth));
        stats_.sah_cost += weight(volume) * double(end - begin);
    }

    void build(std::uint32_t index, std::uint32_t begin, std::uint32_t end, const BBox& volume, BBox split_box,
               int depth) {
        const std::size_t n = end - begin;
        if (n <= leaf_size_) return make_leaf(index, begin, end, volume, depth);
        if (depth >= Bih::max_depth) {
            stats_.depth_limit_leaves++;
            return make_leaf(index, begin, end, volume, depth);
        }
        if (depth + 16 < Bih::max_depth && cut_empty_space(index, begin, end, volume, split_box, depth)) return;
        int axis = 0;
        std::uint32_t middle = begin;
        float mid = 0.0f;
        bool split = false;
        // Each try halves the split box; float resolution ends it after at most ~280 tries per axis.
        for (int tries = 0; tries < 1024 && !split; ++tries) {
            axis = longest_axis(split_box);
            const float lo = split_box.lo[axis], hi = split_box.hi[axis];
            mid = lo * 0.5f + hi * 0.5f;
            if (!(mid > lo && mid < hi)) break;  // the box cannot be halved any more
            const auto it = std::partition(order_.begin() + begin, order_.begin() + end,
                                           [&](std::uint32_t t) { return centers_[t][axis] <= mid; });
            middle = std::uint32_t(it - order_.begin());
            if (middle == begin) split_box.lo[axis] = mid;     // everything right of the plane
            else if (middle == end) split_box.hi[axis] = mid;  // everything left of it
            else split = true;
        }
        if (!split) return make_leaf(index, begin, end, volume, depth);

        float left_max = -infinity, right_min = infinity;
        for (std::uint32_t i = begin; i < middle; ++i) left_max = std::max(left_max, boxes_[order_[i]].hi[axis]);
        for (std::uint32_t i = middle; i < end; ++i) right_min = std::min(right_min, boxes_[order_[i]].lo[axis]);
        BOXWOOD_CHECK(nodes_.size() + 2 < (std::size_t(1) << 30));
        const std::uint32_t child = std::uint32_t(nodes_.size());
        nodes_.push_back({});
        nodes_.push_back({});
        nodes_[index] = BihNode{std::uint32_t(axis) | child << 2, 0, {left_max, right_min}};
        stats_.sah_cost += weight(volume);

        BBox left_volume = volume, right_volume = volume;
        left_volume.hi[axis] = std::min(volume.hi[axis], left_max);
        right_volume.lo[axis] = std::max(volume.lo[axis], right_min);
        BBox left_split = split_box, right_split = split_box;
        left_split.hi[axis] = mid;
        right_split.lo[axis] = mid;
        build(child, begin, middle, left_volume, left_split, depth + 1);
        build(child + 1, middle, end, right_volume, right_split, depth + 1);
    }

    /// Our addition to the paper's scheme: a node's volume is clipped on one side of one axis per
    /// level, so it can stay far larger than its triangles. When the emptiest side of the volume
    /// is more than empty_cut_fraction of its extent, a node with one live child (the volume
    /// trimmed to the triangles on that side) and an empty leaf cuts it away. Returns true if it
    /// made such a node (and built below it).
    bool cut_empty_space(std::uint32_t index, std::uint32_t begin, std::uint32_t end, const BBox& volume,
                         const BBox& split_box, int depth) {
        BBox objects;
        for (std::uint32_t i = begin; i < end; ++i) objects.extend(boxes_[order_[i]]);
        int best_axis = -1;
        bool best_upper = false;
        double best_gap = empty_cut_fraction;
        for (int a = 0; a < 3; ++a) {
            const double e = double(volume.hi[a]) - double(volume.lo[a]);
            if (!(e > 0.0)) continue;
            const double gap_lo = (double(objects.lo[a]) - double(volume.lo[a])) / e;
            const double gap_hi = (double(volume.hi[a]) - double(objects.hi[a])) / e;
            if (gap_lo > best_gap) best_gap = gap_lo, best_axis = a, best_upper = false;
            if (gap_hi > best_gap) best_gap = gap_hi, best_axis = a, best_upper = true;
        }
        if (best_axis < 0) return false;
        const int a = best_axis;
        BOXWOOD_CHECK(nodes_.size() + 2 < (std::size_t(1) << 30));
        const std::uint32_t child = std::uint32_t(nodes_.size());
        nodes_.push_back({});
        nodes_.push_back({});
        BBox trimmed = volume;
        std::uint32_t live, empty;
        if (best_upper) {
            // Left child: everything (x <= objects.hi); right child: empty, never reached.
            nodes_[index] = BihNode{std::uint32_t(a) | child << 2, 0, {objects.hi[a], infinity}};
            trimmed.hi[a] = objects.hi[a];
            live = child, empty = child + 1;
        } else {
            nodes_[index] = BihNode{std::uint32_t(a) | child << 2, 0, {-infinity, objects.lo[a]}};
            trimmed.lo[a] = objects.lo[a];
            live = child + 1, empty = child;
        }
        stats_.sah_cost += weight(volume);
        BBox nothing = volume;
        if (best_upper) nothing.lo[a] = objects.hi[a];
        else nothing.hi[a] = objects.lo[a];
        make_leaf(empty, begin, begin, nothing, depth + 1);
        build(live, begin, end, trimmed, split_box, depth + 1);
        return true;
    }

    static constexpr double empty_cut_fraction = 0.2;

    std::vector<BihNode>& nodes_;
    AccelStats& stats_;
    std::size_t leaf_size_;
    std::vector<BBox> boxes_;
    std::vector<Vec3> centers_;
    std::vector<std::uint32_t> order_;
    double root_area_ = 0.0;
};

}  // namespace

Bih::Bih(std::span<const Triangle> triangles, const BuildOptions& options) : test_(options.triangle_test) {
    const auto start = std::chrono::steady_clock::now();
    if (triangles.size() >= (std::size_t(1) << 30))
        throw InvalidArgument("bih: at most 2^30 - 1 triangles (got " + std::to_string(triangles.size()) + ")");
    std::vector<Triangle> kept;
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        if (is_degenerate(triangles[i])) continue;
        kept.push_back(triangles[i]);
        ids.push_back(std::uint32_t(i));
        bounds_.extend(triangles[i].bounds());
    }
    stats_.accel = "bih";
    stats_.triangles = triangles.size();
    stats_.degenerate = triangles.size() - kept.size();
    if (!kept.empty()) {
        BihBuilder builder(kept, options.leaf_size, nodes_, stats_);
        const std::vector<std::uint32_t> order = builder.run(bounds_);
        triangles_.reserve(order.size());
        prim_ids_.reserve(order.size());
        for (std::uint32_t i : order) {
            triangles_.push_back(kept[i]);
            prim_ids_.push_back(ids[i]);
        }
    }
    nodes_.shrink_to_fit();
    stats_.nodes = nodes_.size();
    stats_.references = triangles_.size();
    stats_.bytes = nodes_.size() * sizeof(BihNode) + triangles_.size() * (sizeof(Triangle) + sizeof(std::uint32_t));
    stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

template <TriangleTest Test, bool AnyHit, bool Count>
bool Bih::traverse(const Ray& ray, Hit& hit, TraversalCounters* counters) const {
    using interval::starts_after;
    if (nodes_.empty() || !is_valid_ray(ray)) return false;
    const interval::IntervalRay r(ray);
    float t0 = ray.tmin, t1 = ray.tmax;
    if (!(t0 <= t1) || !interval::clip_to_box(bounds_, r, t0, t1)) return false;
    const TriangleTester<Test> tester(ray);
    const BihNode* nodes = nodes_.data();
    const Triangle* tris = triangles_.data();
    const std::uint32_t* prim_ids = prim_ids_.data();
    float best_t = ray.tmax;
    std::uint64_t visited = 0, tested = 0;

    struct Entry {
        std::uint32_t node;
        float t0, t1;
    };
    Entry stack[max_depth + 2];
    int top = 0;
    std::uint32_t current = 0;
    bool found = false;
    for (;;) {
        bool at_leaf = true;
        BihNode node = nodes[current];
        for (;;) {
            if constexpr (Count) visited++;
            if (node.is_leaf()) break;
            const int a = node.axis();
            // Left child: the slab x[a] <= clip[0]; right child: x[a] >= clip[1]. The near child
            // is the left one for a positive direction component, the right one otherwise.
            const bool negative = std::signbit(r.inv_dir[a]);
            const float t_left = (node.clip[0] - r.org[a]) * r.inv_dir[a];
            const float t_right = (node.clip[1] - r.org[a]) * r.inv_dir[a];
            const std::uint32_t near_child = negative ? node.child() + 1 : node.child();
            const std::uint32_t far_child = negative ? node.child() : node.child() + 1;
            // Where the ray leaves the near slab and enters the far one (NaN: on the plane with a
            // zero direction component, which the comparisons below treat as inside).
            float lo, hi, near_exit, far_entry;
            interval::plane_distance(negative ? t_right : t_left, r, a, lo, near_exit);
            interval::plane_distance(negative ? t_left : t_right, r, a, far_entry, hi);
            const float near_t1 = near_exit < t1 ? near_exit : t1;
            const float far_t0 = far_entry > t0 ? far_entry : t0;
            const bool visit_near = t0 <= near_t1;
            const bool visit_far = far_t0 <= t1 && !starts_after(far_t0, best_t);
            if (visit_near) {
                if (visit_far) stack[top++] = Entry{far_child, far_t0, t1};
                current = near_child;
                t1 = near_t1;
            } else if (visit_far) {
                current = far_child;
                t0 = far_t0;
            } else {
                at_leaf = false;
                break;
            }
            BOXWOOD_DCHECK(top <= max_depth + 1);
            node = nodes[current];
        }
        if (at_leaf) {
            const std::uint32_t first = node.first, end = first + node.count();
            if constexpr (Count) tested += node.count();
            for (std::uint32_t i = first; i < end; ++i) {
                TriangleHit h;
                if (!tester(ray, tris[i], best_t, h)) continue;
                if constexpr (AnyHit) {
                    found = true;
                    break;
                } else if (keep_closest(h, prim_ids[i], best_t, hit)) {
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

Hit Bih::intersect(const Ray& ray) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) traverse<TriangleTest::watertight, false, false>(ray, hit, nullptr);
    else traverse<TriangleTest::moller_trumbore, false, false>(ray, hit, nullptr);
    return hit;
}

bool Bih::occluded(const Ray& ray) const {
    Hit hit;
    return test_ == TriangleTest::watertight ? traverse<TriangleTest::watertight, true, false>(ray, hit, nullptr)
                                             : traverse<TriangleTest::moller_trumbore, true, false>(ray, hit, nullptr);
}

Hit Bih::intersect_counted(const Ray& ray, TraversalCounters& counters) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) traverse<TriangleTest::watertight, false, true>(ray, hit, &counters);
    else traverse<TriangleTest::moller_trumbore, false, true>(ray, hit, &counters);
    return hit;
}

}  // namespace boxwood
