#include "boxwood/accel/octree/octree.h"

#include <chrono>
#include <cmath>
#include <deque>

#include "../grid/space_common.h"

namespace boxwood {

namespace {

constexpr std::uint64_t max_total_refs = std::uint64_t(1) << 31;

/// Child c of box (lo, hi) split at its centre.
void child_box(const double lo[3], const double hi[3], int c, double out_lo[3], double out_hi[3]) {
    for (int a = 0; a < 3; ++a) {
        const double mid = 0.5 * (lo[a] + hi[a]);
        const bool upper = (c >> a) & 1;
        out_lo[a] = upper ? mid : lo[a];
        out_hi[a] = upper ? hi[a] : mid;
    }
}

struct Builder {
    const std::vector<space::DBox>& boxes;
    int leaf_size;
    int max_depth;
    std::uint64_t cap;
    std::vector<OctreeNode>& nodes;
    std::vector<std::uint32_t>& refs;
    std::uint64_t projected_refs;  ///< references if every pending node became a leaf now

    Builder(const std::vector<space::DBox>& b, int leaf, int depth, std::uint64_t c, std::vector<OctreeNode>& n,
            std::vector<std::uint32_t>& r, std::uint64_t start_refs)
        : boxes(b), leaf_size(leaf), max_depth(depth), cap(c), nodes(n), refs(r), projected_refs(start_refs) {}
    bool capped = false;
    std::uint64_t depth_reached = 0;
    double sah = 0.0, root_area = 1.0;
    std::uint64_t empty_leaves = 0;
    std::uint64_t depth_limit_leaves = 0, reference_limit_leaves = 0;
    double min_side = 0.0;  ///< cells this small are not split (they cannot beat the margin)
    double margin = 0.0;
    const std::vector<Triangle>* tris_in = nullptr;

    /// A cell waiting to be split or made a leaf. Cells are processed breadth first, so the
    /// reference budget goes to coarse levels everywhere before fine levels anywhere.
    struct Pending {
        std::uint32_t node;
        std::vector<std::uint32_t> tris;
        double lo[3], hi[3];
        int depth;
        std::size_t parent_count;
    };
    std::deque<Pending> queue;

    void run() {
        while (!queue.empty()) {
            Pending p = std::move(queue.front());
            queue.pop_front();
            build(p.node, std::move(p.tris), p.lo, p.hi, p.depth, p.parent_count);
        }
    }

    void make_leaf(std::uint32_t node, const std::vector<std::uint32_t>& tris, const double lo[3], const double hi[3]) {
        nodes[node].index = std::uint32_t(refs.size());
        nodes[node].count = std::uint32_t(tris.size());
        refs.insert(refs.end(), tris.begin(), tris.end());
        const space::DBox b{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
        sah += space::surface_area(b) / root_area * double(tris.size());
        empty_leaves += tris.empty();
    }

    void build(std::uint32_t node, std::vector<std::uint32_t> tris, const double lo[3], const double hi[3], int depth,
               std::size_t parent_count) {
        depth_reached = std::max<std::uint64_t>(depth_reached, std::uint64_t(depth));
        if (tris.size() <= std::size_t(leaf_size)) return make_leaf(node, tris, lo, hi);
        if (depth >= max_depth) {
            capped = true;
            ++depth_limit_leaves;
            return make_leaf(node, tris, lo, hi);
        }
        if (hi[0] - lo[0] < min_side) return make_leaf(node, tris, lo, hi);
        double mid[3];
        for (int a = 0; a < 3; ++a) mid[a] = 0.5 * (lo[a] + hi[a]);
        std::vector<std::uint32_t> child[8];
        for (const std::uint32_t t : tris) {
            const space::DBox& b = boxes[t];
            // Which halves the (grown) box touches on each axis; touching the plane counts for both.
            int lo_mask = 0, hi_mask = 0;
            for (int a = 0; a < 3; ++a) {
                if (b.lo[a] <= mid[a]) lo_mask |= 1 << a;
                if (b.hi[a] >= mid[a]) hi_mask |= 1 << a;
            }
            const bool one_child = lo_mask == 0 || hi_mask == 0 || (lo_mask & hi_mask) == 0;
            for (int c = 0; c < 8; ++c) {
                bool in = true;
                for (int a = 0; a < 3; ++a) in = in && (((c >> a) & 1) ? (hi_mask >> a) & 1 : (lo_mask >> a) & 1);
                if (!in) continue;
                // Boxes overlap; the triangle itself must come within the margin of the child.
                double clo[3], chi[3];
                if (!one_child) {
                    child_box(lo, hi, c, clo, chi);
                    if (!space::triangle_overlaps_box((*tris_in)[t], clo, chi, margin)) continue;
                }
                child[c].push_back(t);
            }
        }
        std::uint64_t sum = 0;
        bool progress = false;
        for (const auto& c : child) {
            sum += c.size();
            progress = progress || c.size() < tris.size();
        }
        // Every child would hold every triangle: splitting cannot separate them.
        if (!progress) return make_leaf(node, tris, lo, hi);
        // A cell that holds just what its parent held, with a child that would hold it all
        // again, while the triangles' union covers the cell from side to side: it lies inside a
        // cluster, such as the triangles around a vertex shared by more than the leaf size, and
        // splitting would only repeat it down to the maximum depth. (A small cluster inside a big
        // cell, a teapot in a stadium, keeps splitting: its union does not cover the cell until
        // the cells shrink to it, and then its children each hold a part.)
        bool full_child = false;
        for (const auto& c : child) full_child = full_child || c.size() == tris.size();
        if (full_child && tris.size() == parent_count) {
            bool covers = true;
            for (int a = 0; a < 3; ++a) {
                double ulo = INFINITY, uhi = -INFINITY;
                for (const std::uint32_t t : tris) ulo = std::min(ulo, boxes[t].lo[a]), uhi = std::max(uhi, boxes[t].hi[a]);
                covers = covers && ulo <= lo[a] && uhi >= hi[a];
            }
            if (covers) return make_leaf(node, tris, lo, hi);
        }
        if (projected_refs - tris.size() + sum > cap) {
            capped = true;
            ++reference_limit_leaves;
            return make_leaf(node, tris, lo, hi);
        }
        projected_refs = projected_refs - tris.size() + sum;
        const std::size_t count = tris.size();
        std::vector<std::uint32_t>().swap(tris);
        const std::uint32_t first = std::uint32_t(nodes.size());
        nodes.resize(nodes.size() + 8);
        nodes[node].index = first;
        nodes[node].count = OctreeNode::inner;
        const space::DBox b{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
        sah += space::surface_area(b) / root_area;
        for (int c = 0; c < 8; ++c) {
            Pending p{first + std::uint32_t(c), std::move(child[c]), {}, {}, depth + 1, count};
            child_box(lo, hi, c, p.lo, p.hi);
            queue.push_back(std::move(p));
        }
    }
};

}  // namespace

Octree::Octree(std::span<const Triangle> input, const BuildOptions& options)
    : max_depth_(options.octree_max_depth), test_(options.triangle_test) {
    options.validate();
    const auto start = std::chrono::steady_clock::now();
    space::KeptTriangles kept = space::keep_non_degenerate(input);
    triangles_ = std::move(kept.triangles);
    prim_ids_ = std::move(kept.prim_ids);
    const std::size_t n = triangles_.size();
    stats_.accel = "octree";
    stats_.triangles = input.size();
    stats_.degenerate = kept.degenerate;
    stats_.reference_cap = std::min<std::uint64_t>(std::uint64_t(options.max_references) * n, max_total_refs);
    if (n > 0) {
        BBox scene;
        for (const Triangle& t : triangles_) scene.extend(t.bounds());
        const double margin = space::cell_margin(scene);
        const std::vector<space::DBox> boxes = space::grown_boxes(triangles_, margin);
        const space::DBox box = space::union_box(boxes, margin);
        // A cube around the scene's box (centred on it), so every cell is a cube and a long thin
        // scene is cut along its length first.
        double side = 0.0;
        for (int a = 0; a < 3; ++a) side = std::max(side, box.hi[a] - box.lo[a]);
        for (int a = 0; a < 3; ++a) {
            const double centre = 0.5 * (box.lo[a] + box.hi[a]);
            lo_[a] = std::min(box.lo[a], centre - 0.5 * side);
            hi_[a] = std::max(box.hi[a], centre + 0.5 * side);
        }
        const space::DBox root{{lo_[0], lo_[1], lo_[2]}, {hi_[0], hi_[1], hi_[2]}};
        nodes_.resize(1);
        Builder b(boxes, options.octree_leaf_size, options.octree_max_depth, stats_.reference_cap, nodes_, refs_, n);
        b.root_area = space::surface_area(root);
        if (!(b.root_area > 0.0)) b.root_area = 1.0;
        std::vector<std::uint32_t> all(n);
        for (std::size_t i = 0; i < n; ++i) all[i] = std::uint32_t(i);
        b.min_side = 8.0 * margin;
        b.margin = margin;
        b.tris_in = &triangles_;
        b.queue.push_back(Builder::Pending{0, std::move(all), {lo_[0], lo_[1], lo_[2]}, {hi_[0], hi_[1], hi_[2]}, 0, n + 1});
        b.run();
        stats_.capped = b.capped;
        stats_.max_depth = b.depth_reached;
        stats_.sah_cost = b.sah;
        stats_.empty_leaves = b.empty_leaves;
        stats_.depth_limit = std::uint64_t(options.octree_max_depth);
        stats_.depth_limit_leaves = b.depth_limit_leaves;
        stats_.reference_limit_leaves = b.reference_limit_leaves;
        stats_.nodes = nodes_.size();
        for (const OctreeNode& node : nodes_) stats_.leaves += node.is_leaf();
    }
    stats_.references = refs_.size();
    stats_.bytes = nodes_.size() * sizeof(OctreeNode) + refs_.size() * sizeof(std::uint32_t) +
                   triangles_.size() * (sizeof(Triangle) + sizeof(std::uint32_t));
    stats_.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

template <TriangleTest Test, bool AnyHit, bool Count>
bool Octree::trace(const Ray& ray, Hit& hit, TraversalCounters* counters) const {
    if (nodes_.empty() || !is_valid_ray(ray)) return false;
    const space::DRay r(ray);
    double root_t0 = space::start_limit(ray.tmin), root_t1 = space::cull_limit(ray.tmax);
    if (!space::slab(r, lo_, hi_, root_t0, root_t1)) return false;
    const TriangleTester<Test> tester(ray);

    struct Entry {
        std::uint32_t node;
        double t0, t1;  ///< where the ray is inside the cell
        double lo[3], hi[3];
    };
    Entry stack[4 * 33 + 1];  // a ray crosses at most 4 children of a node, one level pushed at a time
    int top = 0;
    stack[top++] = Entry{0, root_t0, root_t1, {lo_[0], lo_[1], lo_[2]}, {hi_[0], hi_[1], hi_[2]}};
    float best_t = ray.tmax;
    const Triangle* tris = triangles_.data();
    const std::uint32_t* ids = prim_ids_.data();
    space::Mailbox mailbox;
    while (top > 0) {
        const Entry e = stack[--top];
        // A cell that starts beyond the closest hit (with slack) cannot hold a tie or better.
        if (e.t0 > space::cull_limit(best_t)) continue;
        const OctreeNode& node = nodes_[e.node];
        if constexpr (Count) counters->nodes_visited++;
        if (node.is_leaf()) {
            if (space::test_cell<Test, AnyHit, Count>(refs_.data() + node.index, node.count, tris, ids, ray, tester,
                                                      best_t, hit, mailbox, counters))
                return true;
            continue;
        }
        // Front to back by the ray's octant: the child holding the entry point first, then one
        // bit flipped at each mid-plane the ray crosses inside the cell, in order of crossing.
        double mid[3], t_cross[3];
        int child = 0, axes[3], n_cross = 0;
        for (int a = 0; a < 3; ++a) {
            mid[a] = 0.5 * (e.lo[a] + e.hi[a]);
            if (ray.dir[a] == 0.0f) {
                // Parallel to the plane. A ray lying in it may take either side: a triangle it
                // could hit there touches the plane, so its grown box is in both children.
                if (r.org[a] >= mid[a]) child |= 1 << a;
                continue;
            }
            const double t = (mid[a] - r.org[a]) * r.inv_dir[a];
            if ((ray.dir[a] > 0.0f) == (t <= e.t0)) child |= 1 << a;
            if (t > e.t0 && t < e.t1) {
                int j = n_cross++;
                for (; j > 0 && t_cross[j - 1] > t; --j) t_cross[j] = t_cross[j - 1], axes[j] = axes[j - 1];
                t_cross[j] = t;
                axes[j] = a;
            }
        }
        // Push the children far to near so the nearest is popped next.
        int seq[4];
        double t_begin[4], t_end[4];
        seq[0] = child;
        t_begin[0] = e.t0;
        for (int j = 0; j < n_cross; ++j) {
            t_end[j] = t_cross[j];
            seq[j + 1] = seq[j] ^ (1 << axes[j]);
            t_begin[j + 1] = t_cross[j];
        }
        t_end[n_cross] = e.t1;
        for (int j = n_cross; j >= 0; --j) {
            Entry& k = stack[top++];
            child_box(e.lo, e.hi, seq[j], k.lo, k.hi);
            k.node = node.index + std::uint32_t(seq[j]);
            k.t0 = t_begin[j];
            k.t1 = t_end[j];
        }
    }
    return false;
}

Hit Octree::intersect(const Ray& ray) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) trace<TriangleTest::watertight, false, false>(ray, hit, nullptr);
    else trace<TriangleTest::moller_trumbore, false, false>(ray, hit, nullptr);
    return hit;
}

bool Octree::occluded(const Ray& ray) const {
    Hit hit;
    return test_ == TriangleTest::watertight ? trace<TriangleTest::watertight, true, false>(ray, hit, nullptr)
                                             : trace<TriangleTest::moller_trumbore, true, false>(ray, hit, nullptr);
}

Hit Octree::intersect_counted(const Ray& ray, TraversalCounters& counters) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) trace<TriangleTest::watertight, false, true>(ray, hit, &counters);
    else trace<TriangleTest::moller_trumbore, false, true>(ray, hit, &counters);
    return hit;
}

}  // namespace boxwood
