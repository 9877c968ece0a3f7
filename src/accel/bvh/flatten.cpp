#include "flatten.h"

#include <cmath>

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

}  // namespace

FlatTree flatten(const BuildTree& tree) {
    FlatTree flat;
    if (tree.nodes.empty()) return flat;
    flat.nodes.reserve(tree.nodes.size() + 1);  // + the pad (one more would double the array)
    flat.leaf_order.reserve(tree.prim_order.size());
    flat.nodes.push_back(make_node(tree.nodes[0].box()));
    if (!tree.nodes[0].leaf()) flat.nodes.push_back(BvhNode{});  // pad: children pairs start at even slots
    struct Item {
        std::uint32_t build_index, flat_index;
    };
    std::vector<Item> stack{{0, 0}};
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        const BuildNode& b = tree.nodes[item.build_index];
        if (b.leaf()) {
            BOXWOOD_CHECK(b.count() <= BvhNode::count_mask);
            flat.nodes[item.flat_index].index = std::uint32_t(flat.leaf_order.size());
            flat.nodes[item.flat_index].bits = b.count();
            for (std::uint32_t i = 0; i < b.count(); ++i) flat.leaf_order.push_back(tree.prim_order[b.first() + i]);
            continue;
        }
        // Children go next to each other so one index addresses both.
        const BBox lb = tree.nodes[b.left()].box();
        const BBox rb = tree.nodes[b.right()].box();
        const Vec3 lc = lb.center(), rc = rb.center();
        int centroid_axis = 0;
        float best = -1.0f;
        for (int a = 0; a < 3; ++a) {
            const float gap = std::fabs(lc[a] - rc[a]);
            if (gap > best) best = gap, centroid_axis = a;
        }
        const auto first = std::uint32_t(flat.nodes.size());
        flat.nodes.push_back(make_node(lb));
        flat.nodes.push_back(make_node(rb));
        BvhNode& parent = flat.nodes[item.flat_index];
        parent.index = first;
        parent.bits = BvhNode::inner_bits(b.axis(), centroid_axis, lc[centroid_axis] <= rc[centroid_axis]);
        stack.push_back({b.right(), first + 1});
        stack.push_back({b.left(), first});
    }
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
