#include "boxwood/accel/octree/octree.h"

#include <chrono>
#include <cmath>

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
    bool capped = false;
    std::uint64_t depth_reached = 0;
    double sah = 0.0, root_area = 1.0;
    std::uint64_t empty_leaves = 0;

    void make_leaf(std::uint32_t node, const std::vector<std::uint32_t>& tris, const double lo[3], const double hi[3]) {
        nodes[node].index = std::uint32_t(refs.size());
        nodes[node].count = std::uint32_t(tris.size());
        refs.insert(refs.end(), tris.begin(), tris.end());
        const space::DBox b{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
        sah += space::surface_area(b) / root_area * double(tris.size());
        empty_leaves += tris.empty();
    }

    void build(std::uint32_t node, std::vector<std::uint32_t> tris, const double lo[3], const double hi[3], int depth) {
        depth_reached = std::max<std::uint64_t>(depth_reached, std::uint64_t(depth));
        if (tris.size() <= std::size_t(leaf_size)) return make_leaf(node, tris, lo, hi);
        if (depth >= max_depth) {
            capped = true;
            return make_leaf(node, tris, lo, hi);
        }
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
            for (int c = 0; c < 8; ++c) {
                bool in = true;
                for (int a = 0; a < 3; ++a) in = in && (((c >> a) & 1) ? (hi_mask >> a) & 1 : (lo_mask >> a) & 1);
                if (in) child[c].push_back(t);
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
        if (projected_refs - tris.size() + sum > cap) {
            capped = true;
            return make_leaf(node, tris, lo, hi);
        }
        projected_refs = projected_refs - tris.size() + sum;
        std::vector<std::uint32_t>().swap(tris);
        const std::uint32_t first = std::uint32_t(nodes.size());
        nodes.resize(nodes.size() + 8);
        nodes[node].index = first;
        nodes[node].count = OctreeNode::inner;
        const space::DBox b{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
        sah += space::surface_area(b) / root_area;
        for (int c = 0; c < 8; ++c) {
            double clo[3], chi[3];
            child_box(lo, hi, c, clo, chi);
            build(first + std::uint32_t(c), std::move(child[c]), clo, chi, depth + 1);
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
        for (int a = 0; a < 3; ++a) lo_[a] = box.lo[a], hi_[a] = box.hi[a];
        nodes_.resize(1);
        Builder b{boxes, options.octree_leaf_size, options.octree_max_depth, stats_.reference_cap, nodes_, refs_, n};
        b.root_area = space::surface_area(box);
        if (!(b.root_area > 0.0)) b.root_area = 1.0;
        std::vector<std::uint32_t> all(n);
        for (std::size_t i = 0; i < n; ++i) all[i] = std::uint32_t(i);
        b.build(0, std::move(all), lo_, hi_, 0);
        stats_.capped = b.capped;
        stats_.max_depth = b.depth_reached;
        stats_.sah_cost = b.sah;
        stats_.empty_leaves = b.empty_leaves;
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
    double t0 = ray.tmin, t1 = ray.tmax;
    if (!space::slab(r, lo_, hi_, t0, t1)) return false;
    const TriangleTester<Test> tester(ray);
    // Children in the order c ^ octant for c = 0..7: the near half before the far half on every
    // axis, where "near" follows the sign of the ray's direction (-0.0 counts as negative).
    int octant = 0;
    for (int a = 0; a < 3; ++a) octant |= std::signbit(r.inv_dir[a]) ? 1 << a : 0;

    struct Entry {
        std::uint32_t node;
        double t_entry;
        double lo[3], hi[3];
    };
    Entry stack[8 * 33 + 1];
    int top = 0;
    stack[top++] = Entry{0, t0, {lo_[0], lo_[1], lo_[2]}, {hi_[0], hi_[1], hi_[2]}};
    float best_t = ray.tmax;
    const Triangle* tris = triangles_.data();
    const std::uint32_t* ids = prim_ids_.data();
    while (top > 0) {
        const Entry e = stack[--top];
        // A cell that starts beyond the closest hit (with slack) cannot hold a tie or better.
        if (e.t_entry > space::cull_limit(best_t)) continue;
        const OctreeNode& node = nodes_[e.node];
        if constexpr (Count) counters->nodes_visited++;
        if (node.is_leaf()) {
            if constexpr (Count) counters->triangles_tested += node.count;
            if (space::test_cell<Test, AnyHit>(refs_.data() + node.index, node.count, tris, ids, ray, tester,
                                               best_t, hit))
                return true;
            continue;
        }
        // Push the children the ray enters, far ones first, so the nearest is popped next.
        Entry kids[8];
        int nk = 0;
        const double limit = space::cull_limit(best_t);
        for (int i = 0; i < 8; ++i) {
            const int c = i ^ octant;
            Entry& k = kids[nk];
            child_box(e.lo, e.hi, c, k.lo, k.hi);
            double c0 = ray.tmin, c1 = limit;
            if (space::slab(r, k.lo, k.hi, c0, c1)) {
                k.node = node.index + std::uint32_t(c);
                k.t_entry = c0;
                ++nk;
            }
        }
        while (nk > 0) stack[top++] = kids[--nk];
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
