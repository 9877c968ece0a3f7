#include "flatten.h"

#include <cmath>

#include <tbb/parallel_invoke.h>

#include "boxwood/core/check.h"

namespace boxwood::bvh {

namespace {

BvhNode make_node(const BBox& box) {
    BvhNode node{};
    node.lo[0] = box.lo.x, node.lo[1] = box.lo.y, node.lo[2] = box.lo.z;
    node.hi[0] = box.hi.x, node.hi[1] = box.hi.y, node.hi[2] = box.hi.z;
    return node;
}

BBox box_of(const BvhNode& n) { return {{n.lo[0], n.lo[1], n.lo[2]}, {n.hi[0], n.hi[1], n.hi[2]}}; }

/// Depth-first layout, computed in parallel: the nodes are placed as a depth-first walk (left
/// child first) would append them, each inner node's pair of children at the end of the array
/// when the node is visited. So an inner node's children land at 2 + 2 x (inner nodes before it
/// in preorder), and a leaf's triangles at (triangles of the leaves before it). Given each
/// subtree's counts, every subtree is placed independently: the layout is the same at any
/// thread count, and the same as a sequential walk's.
class Flattener {
public:
    Flattener(const BuildTree& tree, FlatTree& flat) : tree_(tree), flat_(flat) {}

    void run() {
        const BuildNode& root = tree_.nodes[0];
        inner_.resize(tree_.nodes.size());
        prims_.resize(tree_.nodes.size());
        count(0, 0);
        // Root, the pad (children pairs start at even slots), two slots per inner node.
        flat_.nodes.resize(root.leaf() ? 1 : 2 + 2 * std::size_t(inner_[0]));
        flat_.leaf_order.resize(prims_[0]);
        flat_.nodes[0] = make_node(root.box());
        if (flat_.nodes.size() > 1) flat_.nodes[1] = BvhNode{};  // the pad (resize leaves it unwritten)
        place(0, 0, 0, 0);
    }

private:
    static constexpr std::uint32_t parallel_threshold = 4096;  // triangles under a node worth a task

    /// Inner nodes and leaf triangles of the subtree at i, bottom-up.
    void count(std::uint32_t i, int depth) {
        const BuildNode& b = tree_.nodes[i];
        if (b.leaf()) {
            BOXWOOD_CHECK(b.count() <= BvhNode::count_mask);
            inner_[i] = 0;
            prims_[i] = b.count();
            return;
        }
        // Subtree sizes are not known yet: the top levels count as tasks (up to 2^12 of them).
        if (depth < 12 && tree_.nodes.size() > 2 * parallel_threshold) {
            tbb::parallel_invoke([&] { count(b.left(), depth + 1); }, [&] { count(b.right(), depth + 1); });
        } else {
            count(b.left(), depth + 1);
            count(b.right(), depth + 1);
        }
        inner_[i] = 1 + inner_[b.left()] + inner_[b.right()];
        prims_[i] = prims_[b.left()] + prims_[b.right()];
    }

    /// Fills the flat node at `slot` (its box is already there) for build node i, with
    /// `inner_before` inner nodes and `prims_before` leaf triangles before it in preorder.
    void place(std::uint32_t i, std::uint32_t slot, std::uint32_t inner_before, std::uint32_t prims_before) {
        const BuildNode& b = tree_.nodes[i];
        BvhNode& node = flat_.nodes[slot];
        if (b.leaf()) {
            node.index = prims_before;
            node.bits = b.count();
            for (std::uint32_t k = 0; k < b.count(); ++k)
                flat_.leaf_order[prims_before + k] = tree_.prim_order[b.first() + k];
            return;
        }
        // Children go next to each other so one index addresses both.
        const BBox lb = tree_.nodes[b.left()].box();
        const BBox rb = tree_.nodes[b.right()].box();
        const Vec3 lc = lb.center(), rc = rb.center();
        int centroid_axis = 0;
        float best = -1.0f;
        for (int a = 0; a < 3; ++a) {
            const float gap = std::fabs(lc[a] - rc[a]);
            if (gap > best) best = gap, centroid_axis = a;
        }
        const std::uint32_t first = 2 + 2 * inner_before;
        flat_.nodes[first] = make_node(lb);
        flat_.nodes[first + 1] = make_node(rb);
        node.index = first;
        node.bits = BvhNode::inner_bits(b.axis(), centroid_axis, lc[centroid_axis] <= rc[centroid_axis]);
        auto left = [&] { place(b.left(), first, inner_before + 1, prims_before); };
        auto right = [&] {
            place(b.right(), first + 1, inner_before + 1 + inner_[b.left()], prims_before + prims_[b.left()]);
        };
        if (prims_[i] >= parallel_threshold) {
            tbb::parallel_invoke(left, right);
        } else {
            left();
            right();
        }
    }

    const BuildTree& tree_;
    FlatTree& flat_;
    UninitVector<std::uint32_t> inner_;  ///< inner nodes in the subtree of each build node
    UninitVector<std::uint32_t> prims_;  ///< leaf triangles in the subtree of each build node
};

}  // namespace

FlatTree flatten(const BuildTree& tree) {
    FlatTree flat;
    if (!tree.nodes.empty()) Flattener(tree, flat).run();
    return flat;
}

void compute_tree_stats(const BvhNodeArray& nodes, AccelStats& stats) {
    stats.nodes = 0;
    stats.leaves = 0;
    stats.max_depth = 0;
    stats.sah_cost = 0.0;
    if (nodes.empty()) return;
    const double root_area = box_of(nodes[0]).surface_area();
    struct Item {
        std::uint32_t index, depth;
    };
    std::vector<Item> stack{{0, 0}};
    double cost = 0.0;
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        const BvhNode& n = nodes[item.index];
        stats.nodes++;
        const double area = box_of(n).surface_area();
        const double rel = root_area > 0.0 ? area / root_area : 1.0;
        stats.max_depth = std::max<std::uint64_t>(stats.max_depth, item.depth);
        if (n.is_leaf()) {
            stats.leaves++;
            cost += rel * double(n.count());
        } else {
            cost += rel;
            stack.push_back({n.index, item.depth + 1});
            stack.push_back({n.index + 1, item.depth + 1});
        }
    }
    stats.sah_cost = cost;
}

}  // namespace boxwood::bvh
