// Binned SAH builder (Wald 2007, "On fast construction of SAH-based BVHs", section 4):
// centroids are binned along each axis of the node's centroid bounds and only the bin
// boundaries are evaluated. Large nodes bin in parallel and both children build as parallel
// tasks (oneTBB); results do not depend on scheduling because every node owns its range of
// the primitive array and the tree is later flattened from the root.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#if defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
#error "find_split needs IEEE NaN: an empty side's cost (inf * 0) must never win"
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include "boxwood/core/check.h"
#include "boxwood/core/simd/float4.h"
#include "builders/build_tree.h"

namespace boxwood::bvh {

namespace {

using simd::Float4;

constexpr int max_bins = 256;  // BuildOptions::validate() enforces bins <= 256
static_assert(max_bins % 8 == 0);
constexpr std::uint32_t parallel_task_threshold = 4096;  // spawn child tasks above this
constexpr std::uint32_t parallel_binning_threshold = 1u << 16;
/// Nodes of this many primitives or more bin into two sets (fill_bins): from 256, the diorama
/// and the bunny built 2-3% faster (from 1024 about as fast), the same trees.
constexpr std::uint32_t two_set_min = 256;

/// A primitive's box and index in one 32-byte record, so binning and partitioning stream
/// through one contiguous array (Embree's layout): the index rides in lane 3 of `lo_index`.
struct PrimRef {
    Float4 lo_index;
    Float4 hi;  ///< lane 3 is 0

    PrimRef() = default;
    PrimRef(const BBox& b, std::uint32_t i)
        : lo_index(b.lo.x, b.lo.y, b.lo.z, std::bit_cast<float>(i)), hi(b.hi.x, b.hi.y, b.hi.z, 0.0f) {}
    Float4 lo() const { return simd::zero_lane3(lo_index); }
    /// The box centre, rounded as BBox::center() rounds it (so as the other builders see it).
    Float4 centroid() const { return (lo() + hi) * Float4(0.5f); }
    std::uint32_t index() const {
        std::uint32_t i;
        std::memcpy(&i, reinterpret_cast<const char*>(&lo_index) + 12, sizeof i);
        return i;
    }
};
static_assert(sizeof(PrimRef) == 32);

/// Box as two SIMD lanes; the empty box is (+inf, -inf).
struct Box4 {
    Float4 lo{std::numeric_limits<float>::infinity()};
    Float4 hi{-std::numeric_limits<float>::infinity()};
    void extend(Float4 l, Float4 h) { lo = min(lo, l), hi = max(hi, h); }
    template <typename B>
    void extend(const B& b) { extend(b.lo, b.hi); }
    BBox to_bbox() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
};

/// A bin's box without default initialisation (reset() sets the bins in use).
struct RawBox4 {
    Float4 lo, hi;
    RawBox4& operator=(const Box4& b) { lo = b.lo, hi = b.hi; return *this; }
    void extend(Float4 l, Float4 h) { lo = min(lo, l), hi = max(hi, h); }
    void extend(const RawBox4& b) { extend(b.lo, b.hi); }
};

/// Per-axis bins of one node: 3 x bins boxes and counts. Only `bins` of each row are reset
/// and used, so a node with few bins costs little.
struct Binning {
    int bins = 0;
    RawBox4 box[3][max_bins];
    std::uint32_t count[3][max_bins];
    void reset(int bin_count) {
        BOXWOOD_DCHECK(bin_count >= 1 && bin_count <= max_bins);
        bins = bin_count;
        const int n = bin_count;  // a local: the stores below could alias the member
        // Each empty box as one 32-byte store where AVX is there (the member-wise Box4
        // assignment took two stores, and gcc a loop of its own per row).
        const Float4 empty_lo(std::numeric_limits<float>::infinity());
        const Float4 empty_hi(-std::numeric_limits<float>::infinity());
        static_assert(sizeof(RawBox4) == 8 * sizeof(float));
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < n; ++b) simd::store_pair(reinterpret_cast<float*>(&box[a][b]), empty_lo, empty_hi);
            // Counts eight at a time (one store with AVX), past n up to a multiple of 8:
            // max_bins is one, and the bins past n are never read.
            for (int b = 0; b < n; b += 8)
                for (int k = 0; k < 8; ++k) count[a][b + k] = 0;
        }
    }
    void merge(const Binning& other) {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < bins; ++b) box[a][b].extend(other.box[a][b]), count[a][b] += other.count[a][b];
    }
};

/// Maps centroids to bins: floor((c - lo) * scale) clamped to [0, bins-1], all axes at once.
struct BinMapping {
    Float4 lo;
    Float4 scale;  ///< bins / extent per axis (slightly less), 0 where the extent is 0
    int bins;
    /// Unsigned out: as indices they need no sign extension (6 instructions a pair of
    /// primitives in bin_two_sets).
    void map(Float4 c, std::uint32_t out[3]) const {
        int b[3];
        simd::to_clamped_int3((c - lo) * scale, 0, bins - 1, b);
        for (int k = 0; k < 3; ++k) out[k] = std::uint32_t(b[k]);
    }
    /// Whether map(c)[axis] < bin, for 1 <= bin < bins: the clamp to [0, bins - 1] cannot change
    /// that comparison, so it is left out, and so is the store of the three bins (the partition
    /// asks this of every primitive).
    bool below(Float4 c, int axis, int bin) const {
        return (simd::truncated_below((c - lo) * scale, bin) >> axis) & 1u;
    }
};

/// Node slots of one subtree built by one thread, taken from the shared counter a chunk at a
/// time: threads building subtrees side by side then hardly contend on the counter or write
/// nodes into the same cache lines (dragon, two threads: binary build 155 -> 150 ms). A
/// subtree over c primitives takes at most 2c - 2 slots for its descendants (`budget`), so
/// however chunks go unused the tree fits in 2n - 1 slots (build()). Chunks of 128: 64 ran 3%
/// slower on the bunny at two threads, 256 left 4 bytes per triangle of unused slots (10M).
struct NodeSlots {
    std::uint32_t next = 0, end = 0;
    std::uint32_t budget = 0;  ///< slots this subtree may still take from the counter (even)
};
constexpr std::uint32_t node_slot_chunk = 128;  // 4 KiB of nodes

/// The best split found for a node: axis -1 when no bin boundary separates its primitives.
struct Split {
    int axis = -1;
    int bin = 0;
    double cost = std::numeric_limits<double>::infinity();
};

class BinnedBuilder {
public:
    BinnedBuilder(const BuildInput& in, BuildTree& tree) : in_(in), tree_(tree) {}

    void build() {
        // Primitive i's box is made here, straight into its reference: this builder takes no
        // boxes (BuildInput::boxes), only the triangles.
        BOXWOOD_CHECK(in_.boxes.empty());
        const std::size_t n = in_.primitive_count();
        tree_.prim_order.resize(n);
        if (n == 0) return;
        refs_.resize(n);  // not written by resize: the parallel loop below touches the pages first
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1u << 14), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                refs_[i] = PrimRef(in_.triangle(i).bounds(), std::uint32_t(i));
        });
        // A full binary tree over n leaves has at most 2n-1 nodes. With chunked slots (NodeSlots)
        // some go unused: the root, 2 per parallel inner node and each serial subtree's budget
        // (2c - 2, c its primitives; the serial subtrees' c add up to at most n) still fit.
        tree_.nodes.resize(2 * n - 1);
        next_node_.store(1);
        build_node(0, 0, std::uint32_t(n), 0, nullptr);
        tree_.nodes.resize(next_node_.load());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1u << 14), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) tree_.prim_order[i] = refs_[i].index();
        });
    }

private:
    /// Bounds of the primitive boxes and of their centroids over refs_[begin, end).
    std::pair<Box4, Box4> bounds(std::uint32_t begin, std::uint32_t end) const {
        auto body = [&](const tbb::blocked_range<std::uint32_t>& r, std::pair<Box4, Box4> acc) {
            for (std::uint32_t i = r.begin(); i != r.end(); ++i) {
                const Float4 c = refs_[i].centroid();
                acc.first.extend(refs_[i].lo(), refs_[i].hi);
                acc.second.extend(c, c);
            }
            return acc;
        };
        auto join = [](std::pair<Box4, Box4> a, const std::pair<Box4, Box4>& b) {
            a.first.extend(b.first);
            a.second.extend(b.second);
            return a;
        };
        if (end - begin < parallel_binning_threshold)
            return body(tbb::blocked_range<std::uint32_t>(begin, end), {});
        return tbb::parallel_reduce(tbb::blocked_range<std::uint32_t>(begin, end, 1u << 14),
                                    std::pair<Box4, Box4>{}, body, join);
    }

    static void bin_one(const PrimRef& ref, const BinMapping& map, Binning& into) {
        const Float4 lo = ref.lo();
        std::uint32_t b[3];
        map.map((lo + ref.hi) * Float4(0.5f), b);
        for (int a = 0; a < 3; ++a) {
            into.box[a][b[a]].extend(lo, ref.hi);
            into.count[a][b[a]]++;
        }
    }

    /// Bins refs_[begin, end) into `acc`, every other primitive through a second set of bins:
    /// neighbouring primitives often fall into the same bins, and each update of a bin's box and
    /// count then waits for the previous one's store; two sets halve that chain. The counts and
    /// the bins' bounds are the same up to the sign of a zero bound (min and max return their
    /// second operand on ties), which the sweep's areas do not see: the same splits and trees.
    /// Not inlined, so the second set's 27 KB live only while it runs, not in find_split's frame
    /// while it waits in a parallel binning.
    [[gnu::noinline]] void bin_two_sets(Binning& acc, const BinMapping& map, std::uint32_t begin,
                                        std::uint32_t end) const {
        Binning second;
        second.reset(acc.bins);
        std::uint32_t i = begin;
        for (; i + 1 < end; i += 2) {
            const PrimRef &p = refs_[i], &q = refs_[i + 1];
            const Float4 p_lo = p.lo(), q_lo = q.lo();
            std::uint32_t pb[3], qb[3];
            map.map((p_lo + p.hi) * Float4(0.5f), pb);
            map.map((q_lo + q.hi) * Float4(0.5f), qb);
            for (int a = 0; a < 3; ++a) {  // interleaved by hand: gcc keeps the stores' order
                acc.box[a][pb[a]].extend(p_lo, p.hi);
                acc.count[a][pb[a]]++;
                second.box[a][qb[a]].extend(q_lo, q.hi);
                second.count[a][qb[a]]++;
            }
        }
        if (i < end) bin_one(refs_[i], map, acc);
        acc.merge(second);
    }

    void fill_bins(Binning& binning, const BinMapping& map, std::uint32_t begin, std::uint32_t end) const {
        auto body = [&](const tbb::blocked_range<std::uint32_t>& r, Binning& acc) {
            if (r.size() >= two_set_min) return bin_two_sets(acc, map, r.begin(), r.end());
            for (std::uint32_t i = r.begin(); i != r.end(); ++i) bin_one(refs_[i], map, acc);
        };
        if (end - begin < parallel_binning_threshold) {
            body(tbb::blocked_range<std::uint32_t>(begin, end), binning);
            return;
        }
        struct Reducer {
            const decltype(body)& fn;
            int bins;
            std::unique_ptr<Binning> acc = std::make_unique<Binning>();
            Reducer(const decltype(body)& f, int b) : fn(f), bins(b) { acc->reset(b); }
            Reducer(Reducer& other, tbb::split) : fn(other.fn), bins(other.bins) { acc->reset(bins); }
            void operator()(const tbb::blocked_range<std::uint32_t>& r) { fn(r, *acc); }
            void join(const Reducer& other) { acc->merge(*other.acc); }
        } reducer(body, binning.bins);
        tbb::parallel_reduce(tbb::blocked_range<std::uint32_t>(begin, end, 1u << 14), reducer);
        binning.merge(*reducer.acc);
    }

    /// Bins the node's centroids and sweeps the bin boundaries of all three axes. Not inlined:
    /// its bins live on this frame only, which is gone before the builder recurses.
    [[gnu::noinline]] Split find_split(const BinMapping& map, std::uint32_t begin, std::uint32_t end,
                                       const Box4& box) const {
        Binning binning;
        binning.reset(map.bins);
        fill_bins(binning, map, begin, end);
        Split best;
        float best_weighted = std::numeric_limits<float>::infinity();  // A_L N_L + A_R N_R (half areas)
        float right_area[max_bins];
        for (int a = 0; a < 3; ++a) {
            if (map.scale[a] == 0.0f) continue;  // all centroids share this coordinate
            Box4 suffix;
            for (int b = map.bins - 1; b > 0; --b) {
                suffix.extend(binning.box[a][b]);
                right_area[b] = simd::half_area(suffix.lo, suffix.hi);
            }
            Box4 prefix;
            std::uint32_t left_count = 0;
            const std::uint32_t total = end - begin;
            for (int b = 1; b < map.bins; ++b) {  // split between bin b-1 and bin b
                prefix.extend(binning.box[a][b - 1]);
                left_count += binning.count[a][b - 1];
                // A side with no primitives needs no test: its bins are all empty, so its box
                // area is +inf and times its count, 0, NaN, which never compares below
                // best_weighted. (Normally neither side is empty, as the first and the last
                // bin each hold a centroid; when bins / extent overflows, all fall in bin 0.)
                const float weighted = simd::half_area(prefix.lo, prefix.hi) * float(left_count) +
                                       right_area[b] * float(total - left_count);
                if (weighted < best_weighted) {
                    best_weighted = weighted;
                    best.axis = a;
                    best.bin = b;
                }
            }
        }
        if (best.axis >= 0) {
            const double node_half_area = simd::half_area(box.lo, box.hi);
            best.cost = node_half_area > 0.0
                            ? in_.traversal_cost + in_.intersection_cost * best_weighted / node_half_area
                            : in_.traversal_cost + in_.intersection_cost * 0.5 * double(end - begin);
        }
        return best;
    }

    void make_leaf(std::uint32_t node_index, std::uint32_t begin, std::uint32_t end) {
        tree_.nodes[node_index].set_leaf(begin, end - begin);
    }

    /// Partitions refs_[begin, end) by `goes_left`, returning the first right index and the
    /// box and centroid bounds of both sides (so children need no bounds pass of their own).
    template <typename Pred>
    std::uint32_t partition_with_bounds(std::uint32_t begin, std::uint32_t end, Pred goes_left, Box4 box[2],
                                        Box4 centroids[2]) {
        PrimRef* refs = refs_.data();
        std::uint32_t i = begin, j = end;
        auto block_pass = [&]<int block>() {
            // Block partition (Edelkamp, Weiss 2016, "BlockQuicksort"): classify a block at
            // each end without branches, noting the misplaced primitives, then swap them in
            // pairs. The one-by-one loop below mispredicts at about every change of side.
            std::uint8_t off_l[block], off_r[block];
            int num_l = 0, num_r = 0, start_l = 0, start_r = 0;
            while (j - i > 2 * block) {
                if (num_l == 0) {
                    start_l = 0;
                    for (int k = 0; k < block; ++k) off_l[num_l] = std::uint8_t(k), num_l += !goes_left(refs[i + k]);
                }
                if (num_r == 0) {
                    start_r = 0;
                    for (int k = 0; k < block; ++k) off_r[num_r] = std::uint8_t(k), num_r += goes_left(refs[j - 1 - k]);
                }
                const int num = std::min(num_l, num_r);
                for (int k = 0; k < num; ++k) std::swap(refs[i + off_l[start_l + k]], refs[j - 1 - off_r[start_r + k]]);
                num_l -= num, num_r -= num, start_l += num, start_r += num;
                if (num_l == 0) i += block;
                if (num_r == 0) j -= block;
            }
            // [begin, i) now all go left and [j, end) right; the one-by-one loop finishes
            // [i, j), and the bounds of the two sides take one pass each. The primitives end up
            // where the one-by-one loop alone would put them (it too swaps the k-th misplaced
            // pair from each end).
            for (std::uint32_t k = begin; k < i; ++k) {
                const Float4 c = refs[k].centroid();
                box[0].extend(refs[k].lo(), refs[k].hi);
                centroids[0].extend(c, c);
            }
            for (std::uint32_t k = end; k-- > j;) {  // downwards, as the loop below goes on: the
                // same order of min/max as before, so even the sign of a zero bound is the same
                const Float4 c = refs[k].centroid();
                box[1].extend(refs[k].lo(), refs[k].hi);
                centroids[1].extend(c, c);
            }
        };
        // Blocks of 128 for big nodes, smaller ones for small nodes (a block pass runs while more
        // than two blocks are left). Smaller nodes went one by one before: blocks of 16 from 64
        // primitives and of 4 from 9 made the default build 0.91-0.99x as long (bunny 0.91,
        // dragon_res2 0.92, the diorama 0.98, one thread), with the same trees byte for byte.
        const std::uint32_t count = end - begin;
        if (count >= 512) block_pass.template operator()<128>();
        else if (count >= 64) block_pass.template operator()<16>();
        else if (count > 8) block_pass.template operator()<4>();
        for (;;) {
            while (i < j && goes_left(refs[i])) {
                const Float4 c = refs[i].centroid();
                box[0].extend(refs[i].lo(), refs[i].hi);
                centroids[0].extend(c, c);
                ++i;
            }
            while (i < j && !goes_left(refs[j - 1])) {
                --j;
                const Float4 c = refs[j].centroid();
                box[1].extend(refs[j].lo(), refs[j].hi);
                centroids[1].extend(c, c);
            }
            if (i >= j) return i;
            std::swap(refs[i], refs[j - 1]);
        }
    }

    /// Two adjacent node slots for a node's children: from `slots` in a serial subtree, else
    /// straight from the counter.
    std::uint32_t take_pair(NodeSlots* slots) {
        if (!slots) {
            const std::uint32_t left = next_node_.fetch_add(2);
            BOXWOOD_CHECK(left + 2 <= tree_.nodes.size());  // the 2n - 1 bound (build())
            return left;
        }
        if (slots->next == slots->end) {
            const std::uint32_t n = std::min(node_slot_chunk, slots->budget);
            BOXWOOD_CHECK(n >= 2);  // the budget covers every pair the subtree can need
            slots->next = next_node_.fetch_add(n);
            slots->end = slots->next + n;
            slots->budget -= n;
            BOXWOOD_CHECK(slots->end <= tree_.nodes.size());
        }
        const std::uint32_t left = slots->next;
        slots->next += 2;
        return left;
    }

    void build_node(std::uint32_t node_index, std::uint32_t begin, std::uint32_t end, int depth, NodeSlots* slots) {
        const auto [box, centroid_box] = bounds(begin, end);
        build_node(node_index, begin, end, depth, box, centroid_box, slots);
    }

    /// Builds the subtree of refs_[begin, end) at node `node_index`. `slots`: the node slots of
    /// the serial subtree this node is in (null above the task threshold).
    void build_node(std::uint32_t node_index, std::uint32_t begin, std::uint32_t end, int depth, const Box4 box,
                    const Box4 centroid_box, NodeSlots* slots) {
        tree_.nodes[node_index].set_box(box.to_bbox());
        const std::uint32_t count = end - begin;
        // A leaf when the node holds at most leaf_size triangles...
        if (count <= std::uint32_t(std::max(1, in_.leaf_size))) return make_leaf(node_index, begin, end);

        // Find the best bin boundary over the three axes. Small nodes use fewer bins: with a
        // handful of centroids most of 32 bins would be empty, and the sweep would dominate.
        const int bins = std::min(in_.bins, std::max(4, int(count)));
        Split best;
        BinMapping map{centroid_box.lo, Float4(0.0f), bins};
        if (depth < sah_depth_limit) {
            float scale[4] = {0, 0, 0, 0};
            for (int a = 0; a < 3; ++a) {
                const float extent = centroid_box.hi[a] - centroid_box.lo[a];
                // Slightly below bins/extent so the maximum centroid lands in the last bin.
                scale[a] = extent > 0.0f ? float(bins) * (1.0f - 1e-6f) / extent : 0.0f;
            }
            map.scale = Float4::load(scale);
            best = find_split(map, begin, end, box);
        }
        // ...or when no split beats the leaf's cost (up to sah_max_leaf_size triangles).
        const double leaf_cost = in_.intersection_cost * double(count);
        if (count <= std::uint32_t(sah_max_leaf_size) && best.axis >= 0 && leaf_cost <= best.cost)
            return make_leaf(node_index, begin, end);

        std::uint32_t mid;
        int axis;
        Box4 child_box[2], child_centroids[2];
        bool bounds_known = false;
        PrimRef* refs = refs_.data();
        if (best.axis >= 0) {
            axis = best.axis;
            const int split_bin = best.bin;
            mid = partition_with_bounds(
                begin, end, [&](const PrimRef& r) { return map.below(r.centroid(), axis, split_bin); }, child_box,
                child_centroids);
            bounds_known = true;
        } else {
            // No usable bin boundary (identical centroids, or past the depth limit): split the
            // range at the median index along the longest centroid axis, which always progresses.
            axis = centroid_box.to_bbox().largest_axis();
            mid = begin + count / 2;
            std::nth_element(refs + begin, refs + mid, refs + end, [&](const PrimRef& a, const PrimRef& b) {
                const float ca = a.centroid()[axis], cb = b.centroid()[axis];
                return ca < cb || (ca == cb && a.index() < b.index());
            });
        }
        const bool parallel = count >= parallel_task_threshold;
        NodeSlots serial_slots;  // the first node below the task threshold starts a serial subtree
        if (!parallel && !slots) {
            serial_slots.budget = 2 * count - 2;
            slots = &serial_slots;
        }
        const std::uint32_t left = take_pair(slots);
        tree_.nodes[node_index].set_inner(left, axis);
        auto build_left = [&] {
            if (bounds_known) build_node(left, begin, mid, depth + 1, child_box[0], child_centroids[0], slots);
            else build_node(left, begin, mid, depth + 1, slots);
        };
        auto build_right = [&] {
            if (bounds_known) build_node(left + 1, mid, end, depth + 1, child_box[1], child_centroids[1], slots);
            else build_node(left + 1, mid, end, depth + 1, slots);
        };
        if (parallel) {
            tbb::parallel_invoke(build_left, build_right);  // slots is null: each child starts afresh
        } else {
            build_left();
            build_right();
        }
        // The serial subtree is done: zero the slots it took and left unused, so every node in
        // [0, next_node_) is written (the kept tree is copied whole by shrink_to_fit, bvh.cpp).
        if (slots == &serial_slots)
            for (std::uint32_t i = serial_slots.next; i < serial_slots.end; ++i) tree_.nodes[i] = BuildNode{};
    }

    const BuildInput& in_;
    BuildTree& tree_;
    UninitVector<PrimRef> refs_;  ///< partitioned in place; a node owns refs_[begin, end)
    std::atomic<std::uint32_t> next_node_{0};
};

}  // namespace

BuildTree build_binned_sah(const BuildInput& input) {
    BuildTree tree;
    BinnedBuilder(input, tree).build();
    tree.leaves_in_order = true;  // a node's children split its range [begin, end) at mid
    return tree;
}

}  // namespace boxwood::bvh
