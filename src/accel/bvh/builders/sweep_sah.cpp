// Full-sweep SAH builder: at every node, every split between consecutive centroids on each of
// the three axes is evaluated exactly. Primitives are sorted once per axis up front; each split
// then stably partitions the other two sorted lists, so the whole build is O(n log n)
// (Wald 2007, "On fast construction of SAH-based bounding volume hierarchies", section 3).
#include <algorithm>
#include <array>
#include <limits>

#include "builders/build_tree.h"

namespace boxwood::bvh {

BuildTree build_sweep_sah(const BuildInput& in) {
    const std::size_t n = in.boxes.size();
    BuildTree tree;
    tree.leaves_in_order = true;  // a node's children split its range at best_split
    if (n == 0) return tree;

    // sorted[axis][begin, end) holds the node's primitives ordered by centroid on that axis.
    std::array<UninitVector<std::uint32_t>, 3> sorted;
    for (int axis = 0; axis < 3; ++axis) {
        sorted[axis].resize(n);
        for (std::size_t i = 0; i < n; ++i) sorted[axis][i] = std::uint32_t(i);
        std::sort(sorted[axis].begin(), sorted[axis].end(), [&](std::uint32_t a, std::uint32_t b) {
            const float ca = centroid(in, a, axis), cb = centroid(in, b, axis);
            return ca < cb || (ca == cb && a < b);
        });
    }
    std::vector<double> right_area(n);        // area of the suffix boxes during a sweep
    std::vector<std::uint8_t> goes_left(n);   // per primitive, during a partition
    std::vector<std::uint32_t> scratch(n);

    tree.nodes.reserve(2 * n);
    tree.nodes.push_back({});
    struct Task {
        std::uint32_t node, begin, end, depth;
    };
    std::vector<Task> stack{{0, 0, std::uint32_t(n), 0}};
    while (!stack.empty()) {
        const Task task = stack.back();
        stack.pop_back();
        const std::uint32_t count = task.end - task.begin;
        BBox box;
        for (std::uint32_t i = task.begin; i < task.end; ++i) box.extend(in.boxes[sorted[0][i]]);
        tree.nodes[task.node].set_box(box);
        auto make_leaf = [&] { tree.nodes[task.node].set_leaf(task.begin, count); };
        // A leaf when the node holds at most leaf_size triangles...
        if (count <= std::uint32_t(std::max(1, in.leaf_size))) {
            make_leaf();
            continue;
        }

        // Sweep each axis: suffix areas right to left, then prefix areas left to right.
        const double node_area = box.surface_area();
        double best_cost = std::numeric_limits<double>::infinity();
        int best_axis = 0;
        std::uint32_t best_split = task.begin + count / 2;  // first index of the right child
        if (int(task.depth) < sah_depth_limit) {
            for (int axis = 0; axis < 3; ++axis) {
                const auto& order = sorted[axis];
                BBox suffix;
                for (std::uint32_t i = task.end; i-- > task.begin + 1;) {
                    suffix.extend(in.boxes[order[i]]);
                    right_area[i] = suffix.surface_area();
                }
                BBox prefix;
                for (std::uint32_t i = task.begin + 1; i < task.end; ++i) {
                    prefix.extend(in.boxes[order[i - 1]]);
                    const double cost = split_cost(in, node_area, prefix.surface_area(), i - task.begin,
                                                   right_area[i], task.end - i);
                    if (cost < best_cost) {
                        best_cost = cost;
                        best_axis = axis;
                        best_split = i;
                    }
                }
            }
            // ...or when no split beats the leaf's cost (up to sah_max_leaf_size triangles).
            const double leaf_cost = in.intersection_cost * double(count);
            if (count <= std::uint32_t(sah_max_leaf_size) && leaf_cost <= best_cost) {
                make_leaf();
                continue;
            }
        }

        // Stable partition of the other two lists by membership in the left half.
        for (std::uint32_t i = task.begin; i < task.end; ++i)
            goes_left[sorted[best_axis][i]] = i < best_split ? 1 : 0;
        for (int axis = 0; axis < 3; ++axis) {
            if (axis == best_axis) continue;
            auto& order = sorted[axis];
            std::uint32_t l = task.begin, r = 0;
            for (std::uint32_t i = task.begin; i < task.end; ++i) {
                if (goes_left[order[i]]) order[l++] = order[i];
                else scratch[r++] = order[i];
            }
            std::copy(scratch.begin(), scratch.begin() + r, order.begin() + l);
        }

        const auto left = std::uint32_t(tree.nodes.size());
        tree.nodes.push_back({});
        tree.nodes.push_back({});
        tree.nodes[task.node].set_inner(left, best_axis);
        stack.push_back({left + 1, best_split, task.end, task.depth + 1});
        stack.push_back({left, task.begin, best_split, task.depth + 1});
    }
    tree.prim_order = std::move(sorted[0]);
    return tree;
}

}  // namespace boxwood::bvh
