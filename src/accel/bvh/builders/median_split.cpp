// Median-split builders: the object median along an axis chosen per node.
#include <algorithm>

#include "builders/build_tree.h"

namespace boxwood::bvh {

BuildTree build_median_split(const BuildInput& in, MedianAxis axis_rule) {
    const std::size_t n = in.boxes.size();
    BuildTree tree;
    tree.leaves_in_order = true;  // a node's children split its range at the median
    tree.prim_order.resize(n);
    for (std::size_t i = 0; i < n; ++i) tree.prim_order[i] = std::uint32_t(i);
    if (n == 0) return tree;
    tree.nodes.reserve(2 * n);
    tree.nodes.push_back({});

    struct Task {
        std::uint32_t node, begin, end, depth;
    };
    std::vector<Task> stack{{0, 0, std::uint32_t(n), 0}};
    while (!stack.empty()) {
        const Task task = stack.back();
        stack.pop_back();
        BBox box;
        for (std::uint32_t i = task.begin; i < task.end; ++i) box.extend(in.boxes[tree.prim_order[i]]);
        BuildNode& node = tree.nodes[task.node];
        node.set_box(box);
        const std::uint32_t count = task.end - task.begin;
        if (count <= std::uint32_t(in.leaf_size)) {
            node.set_leaf(task.begin, count);
            continue;
        }
        const int axis = axis_rule == MedianAxis::alternate ? int(task.depth % 3) : box.largest_axis();
        const std::uint32_t mid = task.begin + count / 2;
        auto* order = tree.prim_order.data();
        // O(n) average: only the median needs to be in place, both halves stay unsorted.
        std::nth_element(order + task.begin, order + mid, order + task.end,
                         [&](std::uint32_t a, std::uint32_t b) {
                             const float ca = centroid(in, a, axis), cb = centroid(in, b, axis);
                             return ca < cb || (ca == cb && a < b);
                         });
        const auto left = std::uint32_t(tree.nodes.size());
        tree.nodes.push_back({});
        tree.nodes.push_back({});
        tree.nodes[task.node].set_inner(left, axis);  // re-fetch: push_back may reallocate
        stack.push_back({left + 1, mid, task.end, task.depth + 1});
        stack.push_back({left, task.begin, mid, task.depth + 1});
    }
    return tree;
}

}  // namespace boxwood::bvh
