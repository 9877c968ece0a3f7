// Binned SAH builder (Wald 2007, "On fast construction of SAH-based BVHs", section 4):
// centroids are binned along each axis of the node's centroid bounds and only the bin
// boundaries are evaluated. Large nodes bin in parallel and both children build as parallel
// tasks (oneTBB); results do not depend on scheduling because every node owns its range of
// prim_order and the tree is later flattened from the root.
#include <algorithm>
#include <atomic>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include "builders/build_tree.h"

namespace boxwood::bvh {

namespace {

constexpr int max_bins = 256;
constexpr std::uint32_t parallel_task_threshold = 4096;   // spawn child tasks above this
constexpr std::uint32_t parallel_binning_threshold = 1u << 16;

struct Bin {
    BBox box;
    std::uint32_t count = 0;
};

/// Per-axis bins of one node, merged across threads for large nodes.
struct Binning {
    int bins = 0;
    Bin bin[3][max_bins];
    void merge(const Binning& other) {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < bins; ++b) {
                bin[a][b].box.extend(other.bin[a][b].box);
                bin[a][b].count += other.bin[a][b].count;
            }
    }
};

/// Maps a centroid coordinate to a bin: floor((c - lo) * bins / extent), clamped.
struct BinMapping {
    BBox centroid_box;
    float scale[3];
    int bins;
    int operator()(const Vec3& c, int axis) const {
        const int b = int((c[axis] - centroid_box.lo[axis]) * scale[axis]);
        return std::clamp(b, 0, bins - 1);
    }
};

class BinnedBuilder {
public:
    BinnedBuilder(const BuildInput& in, BuildTree& tree) : in_(in), tree_(tree) {}

    void build() {
        const std::size_t n = in_.boxes.size();
        tree_.prim_order.resize(n);
        for (std::size_t i = 0; i < n; ++i) tree_.prim_order[i] = std::uint32_t(i);
        if (n == 0) return;
        tree_.nodes.resize(2 * n - 1);  // a full binary tree over n leaves has at most 2n-1 nodes
        next_node_.store(1);
        build_node(0, 0, std::uint32_t(n), 0);
        tree_.nodes.resize(next_node_.load());
    }

private:
    /// Bounds of the primitive boxes and of their centroids over prim_order[begin, end).
    std::pair<BBox, BBox> bounds(std::uint32_t begin, std::uint32_t end) const {
        auto body = [&](const tbb::blocked_range<std::uint32_t>& r, std::pair<BBox, BBox> acc) {
            for (std::uint32_t i = r.begin(); i != r.end(); ++i) {
                const std::uint32_t p = tree_.prim_order[i];
                acc.first.extend(in_.boxes[p]);
                acc.second.extend(in_.centroids[p]);
            }
            return acc;
        };
        auto join = [](std::pair<BBox, BBox> a, const std::pair<BBox, BBox>& b) {
            a.first.extend(b.first);
            a.second.extend(b.second);
            return a;
        };
        if (end - begin < parallel_binning_threshold)
            return body(tbb::blocked_range<std::uint32_t>(begin, end), {});
        return tbb::parallel_reduce(tbb::blocked_range<std::uint32_t>(begin, end, 1u << 14),
                                    std::pair<BBox, BBox>{}, body, join);
    }

    void fill_bins(Binning& binning, const BinMapping& map, std::uint32_t begin, std::uint32_t end) const {
        auto body = [&](const tbb::blocked_range<std::uint32_t>& r, Binning& acc) {
            for (std::uint32_t i = r.begin(); i != r.end(); ++i) {
                const std::uint32_t p = tree_.prim_order[i];
                for (int a = 0; a < 3; ++a) {
                    Bin& bin = acc.bin[a][map(in_.centroids[p], a)];
                    bin.box.extend(in_.boxes[p]);
                    bin.count++;
                }
            }
        };
        binning.bins = map.bins;
        if (end - begin < parallel_binning_threshold) {
            body(tbb::blocked_range<std::uint32_t>(begin, end), binning);
            return;
        }
        struct Reducer {
            const decltype(body)& fn;
            int bins;
            std::unique_ptr<Binning> acc = std::make_unique<Binning>();
            Reducer(const decltype(body)& f, int b) : fn(f), bins(b) { acc->bins = b; }
            Reducer(Reducer& other, tbb::split) : fn(other.fn), bins(other.bins) { acc->bins = bins; }
            void operator()(const tbb::blocked_range<std::uint32_t>& r) { fn(r, *acc); }
            void join(const Reducer& other) { acc->merge(*other.acc); }
        } reducer(body, map.bins);
        tbb::parallel_reduce(tbb::blocked_range<std::uint32_t>(begin, end, 1u << 14), reducer);
        binning.merge(*reducer.acc);
    }

    void make_leaf(std::uint32_t node_index, std::uint32_t begin, std::uint32_t end) {
        BuildNode& node = tree_.nodes[node_index];
        node.leaf = true;
        node.first = begin;
        node.count = end - begin;
    }

    void build_node(std::uint32_t node_index, std::uint32_t begin, std::uint32_t end, int depth) {
        const auto [box, centroid_box] = bounds(begin, end);
        tree_.nodes[node_index].box = box;
        const std::uint32_t count = end - begin;
        if (count <= 1) return make_leaf(node_index, begin, end);

        // Find the best bin boundary over the three axes.
        int best_axis = -1, best_bin = 0;
        double best_cost = std::numeric_limits<double>::infinity();
        BinMapping map{centroid_box, {0, 0, 0}, in_.bins};
        if (depth < sah_depth_limit) {
            for (int a = 0; a < 3; ++a) {
                const float extent = centroid_box.hi[a] - centroid_box.lo[a];
                // Scale slightly below bins/extent so the maximum centroid lands in the last bin.
                map.scale[a] = extent > 0.0f ? float(in_.bins) * (1.0f - 1e-6f) / extent : 0.0f;
            }
            auto binning = std::make_unique<Binning>();
            fill_bins(*binning, map, begin, end);
            const double node_area = box.surface_area();
            double right_area[max_bins];
            std::uint32_t right_count[max_bins];
            for (int a = 0; a < 3; ++a) {
                if (map.scale[a] == 0.0f) continue;  // all centroids share this coordinate
                const Bin* bins = binning->bin[a];
                BBox suffix;
                std::uint32_t suffix_count = 0;
                for (int b = in_.bins - 1; b > 0; --b) {
                    suffix.extend(bins[b].box);
                    suffix_count += bins[b].count;
                    right_area[b] = suffix.surface_area();
                    right_count[b] = suffix_count;
                }
                BBox prefix;
                std::uint32_t prefix_count = 0;
                for (int b = 1; b < in_.bins; ++b) {  // split between bin b-1 and bin b
                    prefix.extend(bins[b - 1].box);
                    prefix_count += bins[b - 1].count;
                    if (prefix_count == 0 || right_count[b] == 0) continue;
                    const double cost = split_cost(in_, node_area, prefix.surface_area(), prefix_count,
                                                   right_area[b], right_count[b]);
                    if (cost < best_cost) {
                        best_cost = cost;
                        best_axis = a;
                        best_bin = b;
                    }
                }
            }
        }
        const double leaf_cost = in_.intersection_cost * double(count);
        if (count <= std::uint32_t(in_.leaf_size) && (best_axis < 0 || leaf_cost <= best_cost))
            return make_leaf(node_index, begin, end);

        std::uint32_t mid;
        int axis;
        auto* order = tree_.prim_order.data();
        if (best_axis >= 0) {
            axis = best_axis;
            mid = std::uint32_t(std::partition(order + begin, order + end,
                                               [&](std::uint32_t p) {
                                                   return map(in_.centroids[p], axis) < best_bin;
                                               }) -
                                order);
        } else {
            // No usable bin boundary (identical centroids, or past the depth limit): split the
            // range at the median index along the longest centroid axis, which always progresses.
            axis = centroid_box.largest_axis();
            mid = begin + count / 2;
            std::nth_element(order + begin, order + mid, order + end, [&](std::uint32_t a, std::uint32_t b) {
                const float ca = in_.centroids[a][axis], cb = in_.centroids[b][axis];
                return ca < cb || (ca == cb && a < b);
            });
        }

        const std::uint32_t left = next_node_.fetch_add(2);
        BuildNode& node = tree_.nodes[node_index];
        node.leaf = false;
        node.axis = std::uint8_t(axis);
        node.left = left;
        node.right = left + 1;
        if (count >= parallel_task_threshold) {
            tbb::parallel_invoke([&] { build_node(left, begin, mid, depth + 1); },
                                 [&] { build_node(left + 1, mid, end, depth + 1); });
        } else {
            build_node(left, begin, mid, depth + 1);
            build_node(left + 1, mid, end, depth + 1);
        }
    }

    const BuildInput& in_;
    BuildTree& tree_;
    std::atomic<std::uint32_t> next_node_{0};
};

}  // namespace

BuildTree build_binned_sah(const BuildInput& input) {
    BuildTree tree;
    BinnedBuilder(input, tree).build();
    return tree;
}

}  // namespace boxwood::bvh
