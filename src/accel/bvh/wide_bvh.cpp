#include "boxwood/accel/bvh/wide_bvh.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstring>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include "boxwood/core/check.h"
#include "boxwood/core/error.h"
#include "build_binary.h"
#include "builders/build_tree.h"
#include "wide/wide_kernels.h"

namespace boxwood {

namespace {

/// The binary nodes the collapse reads: the flattened tree's (BvhNode) or the builder's own
/// (BuildNode, when its leaves are in order). Both hold lo, index, hi: a leaf's first triangle in
/// leaf order, an inner node's left child (the right one next to it).
BBox box_of(const BvhNode& n) { return {{n.lo[0], n.lo[1], n.lo[2]}, {n.hi[0], n.hi[1], n.hi[2]}}; }
BBox box_of(const bvh::BuildNode& n) { return n.box(); }
bool is_leaf(const BvhNode& n) { return n.is_leaf(); }
bool is_leaf(const bvh::BuildNode& n) { return n.leaf(); }

/// The SAH cost model of the collapse: a wide node's test costs `node` and a leaf `block` per
/// four triangles (SIMD leaves) or `triangle` per triangle (the scalar ISA), each weighted by
/// the area of its box. A leaf holds at most `max_leaf` triangles unless the binary tree itself
/// made a bigger one. Measured on the bunny (diffuse and shadow rays, AVX-512): block 0.7 / 1 /
/// 1.5, max_leaf 4 / 8 / 16 and binary leaf size 1 instead of 4 all land within 2% of each
/// other, so these are the plain choices.
struct CollapseCosts {
    float node = 1.0f;
    float block = 1.0f;
    float triangle = 0.3f;
    std::uint32_t max_leaf = 8;
};

/// W-wide nodes and leaf blocks laid over a vector of 64-byte lines (WideBvh's storage) and
/// addressed in 16-byte units (WideBvh::node()), so the collapse writes them where the traversal
/// reads them: no copy after it.
template <int W, class Lines>
class UnitArena {
public:
    static constexpr std::uint32_t unit = std::uint32_t(WideBvh::unit_bytes);
    static constexpr std::uint32_t node_units = sizeof(WideNode<W>) / unit;
    static constexpr std::uint32_t block_units = sizeof(TriBlock4) / unit;
    static constexpr std::uint32_t line_units = sizeof(typename Lines::value_type) / unit;
    static_assert(sizeof(WideNode<W>) % unit == 0 && sizeof(TriBlock4) % unit == 0 && line_units == 64 / unit);
    /// `units` rounded up to a whole line: where a node may start.
    static std::uint64_t to_line(std::uint64_t units) { return (units + line_units - 1) / line_units * line_units; }

    explicit UnitArena(Lines& lines) : lines_(lines) {}
    /// Storage for `units` units (a whole number of lines), not zeroed: the collapse writes
    /// every unit (pad() the ones before a line's end).
    void resize(std::uint64_t units) {
        BOXWOOD_CHECK(units % line_units == 0);
        lines_.resize(units / line_units);
    }
    WideNode<W>& node(std::uint32_t ref) { return *reinterpret_cast<WideNode<W>*>(at(ref)); }
    TriBlock4& block(std::uint32_t ref) { return *reinterpret_cast<TriBlock4*>(at(ref)); }
    /// Zeros from unit `from` to the next line's start; returns that start.
    std::uint64_t pad(std::uint64_t from) {
        const std::uint64_t to = to_line(from);
        std::memset(at(std::uint32_t(from)), 0, std::size_t(to - from) * unit);
        return to;
    }

private:
    unsigned char* at(std::uint32_t ref) {
        return reinterpret_cast<unsigned char*>(lines_.data()) + std::size_t(ref) * unit;
    }
    Lines& lines_;
};

/// Collapses the flattened binary tree into W-wide nodes by dynamic programming over the
/// binary tree (the SAH-optimal collapse of Ylitie, Karras, Laine 2017, "Efficient incoherent
/// ray traversal on GPUs through compressed wide BVHs"): cost(n, i) is the least SAH cost of
/// representing binary subtree n by at most i children of its wide parent, each one a leaf
/// (any subtree of up to max_leaf triangles, which are consecutive in leaf order) or a wide
/// node. The greedy alternative (open the largest-area child until W) fills nodes worse and
/// never merges small subtrees into one leaf. Child order within a node follows the binary
/// tree's order; nodes are emitted depth-first, parents before children, each followed by its
/// leaves' blocks (WideBvh::node()).
template <int W, class Out, class BinaryNodes>
class Collapser {
public:
    /// With `blocks`, leaves are TriBlock4s made from the input triangles `input` through
    /// `prims` (the primitive ids in leaf order), in edge form with `edges` (TriBlock4).
    Collapser(const BinaryNodes& bin, Out& out, bool blocks, bool edges, std::span<const Triangle> input,
              const LeafPrimIds& prims, const CollapseCosts& costs)
        : bin_(bin), out_(out), blocks_(blocks), edges_(edges), input_(input), prims_(prims), costs_(costs) {}

    void run() {
        if (bin_.empty()) return;
        if (is_leaf(bin_[0])) {  // one leaf: a root with a single child
            const std::uint32_t count = bin_[0].count(), blocks = blocks_ ? (count + 3) / 4 : 0;
            const std::uint64_t used = Out::node_units + std::uint64_t(blocks) * Out::block_units;
            out_.resize(Out::to_line(used));
            node_count_ = 1;
            resize_blocks(blocks);
            init_node(0);
            set_child(0, 0, 0, leaf_ref(bin_[0].index, count, 0, Out::node_units), count);
            out_.pad(used);
            if (blocks_) write_blocks();
            return;
        }
        root_area_ = box_of(bin_[0]).surface_area();
        if (!std::isfinite(root_area_)) root_area_ = 0.0;
        node_.resize(bin_.size());  // every field is written before it is read: by compute_costs,
        // and sizes (of the nodes placed as wide nodes) by count_sizes
        compute_costs(0, 0);
        BOXWOOD_CHECK(node_[0].first == 0 && node_[0].count == prims_.size());  // the leaves cover the leaf order
        const Sizes total = count_sizes(0, 0);
        // References are 32-bit unit indices: 64 GiB of nodes and blocks.
        if (total.units > std::numeric_limits<std::uint32_t>::max())
            throw InvalidArgument("the wide BVH of " + std::to_string(prims_.size()) +
                                  " triangles would need 64 GiB or more of nodes and blocks");
        out_.resize(total.units);
        node_count_ = total.nodes;
        resize_blocks(total.blocks);
        place(0, 0, 0, 0);
        if (blocks_) write_blocks();
    }
    std::size_t node_count() const { return node_count_; }
    std::size_t block_count() const { return block_first_.size(); }

private:
    static constexpr float no_cost = std::numeric_limits<float>::infinity();

    float& cost(std::uint32_t n, int slots) { return node_[n].cost[slots - 1]; }
    /// Area relative to the root's, computed in double (float areas overflow for boxes near
    /// 1e19 and beyond, and costs of inf would make every choice a tie).
    float area(std::uint32_t n) const {
        return root_area_ > 0.0 ? float(box_of(bin_[n]).surface_area() / root_area_) : 1.0f;
    }
    bool binary_leaf(std::uint32_t n) const { return is_leaf(bin_[n]); }

    /// Subtree n as one leaf, its area relative to the root's being `rel_area` (area(n)).
    float leaf_cost(std::uint32_t n, float rel_area) const {
        const std::uint32_t count = node_[n].count;
        if (count > costs_.max_leaf && !binary_leaf(n)) return no_cost;
        const float unit = blocks_ ? costs_.block * float((count + 3) / 4) : costs_.triangle * float(count);
        return rel_area * unit;
    }
    /// The least cost of n's two children in `slots` slots (2 <= slots <= W), and the split.
    float distribute(std::uint32_t n, int slots, int* left_slots = nullptr) {
        const std::uint32_t l = bin_[n].index, r = l + 1;
        float best = no_cost;
        for (int k = 1; k < slots; ++k) {
            const float c = cost(l, k) + cost(r, slots - k);
            if (c < best) best = c, left_slots ? *left_slots = k : 0;
        }
        return best;
    }
    /// distribute(n, s) for every s in 2..W at once, as best[s - 1] (best[0] = no_cost): for each
    /// left share k, one fixed-length pass over all s, which gcc unrolls (the same sums and the
    /// same minimum as distribute's scan, so the same floats). Bunny: 9.3M -> 7.1M instructions.
    void distribute_all(std::uint32_t n, float best[W]) {
        const std::uint32_t l = bin_[n].index, r = l + 1;
        float right[2 * W];  // right[W + j] = cost(r, j + 1); no_cost below W
        for (int j = 0; j < W; ++j) right[j] = no_cost, right[W + j] = cost(r, j + 1);
        for (int j = 0; j < W; ++j) best[j] = no_cost;
        for (int k = 1; k < W; ++k) {
            const float left = cost(l, k);
            for (int j = 0; j < W; ++j) best[j] = std::min(best[j], left + right[W + j - k]);  // s = j + 1
        }
    }
    /// Whether subtree n becomes one leaf of its wide parent: decided once, in compute_costs.
    bool as_leaf(std::uint32_t n) const { return node_[n].leaf != 0; }

    /// Children before parents: subtree n's triangle range and cost(n, 1..W). In the top levels
    /// of a big tree the two subtrees run as parallel tasks; each writes only its own nodes'
    /// entries.
    void compute_costs(std::uint32_t n, int depth) {
        if (binary_leaf(n)) {
            node_[n].leaf = 1;
            node_[n].first = bin_[n].index;
            node_[n].count = bin_[n].count();
            const float c = leaf_cost(n, area(n));
            for (int i = 1; i <= W; ++i) cost(n, i) = c;
            return;
        }
        const std::uint32_t l = bin_[n].index, r = l + 1;
        if (depth < cost_parallel_depth && bin_.size() >= cost_parallel_nodes) {
            tbb::parallel_invoke([&] { compute_costs(l, depth + 1); }, [&] { compute_costs(r, depth + 1); });
        } else {
            compute_costs(l, depth + 1);
            compute_costs(r, depth + 1);
        }
        // Subtrees are contiguous in leaf order (flatten() lays them out so; builders with
        // leaves_in_order build them so): checked, as a wrong flag would mix up leaves.
        BOXWOOD_CHECK(node_[r].first == node_[l].first + node_[l].count);
        node_[n].first = node_[l].first;
        node_[n].count = node_[l].count + node_[r].count;
        float split[W];  // split[s - 1] = distribute(n, s)
        distribute_all(n, split);
        const float rel_area = area(n);
        const float as_one_leaf = leaf_cost(n, rel_area), as_wide = rel_area * costs_.node + split[W - 1];
        node_[n].leaf = as_one_leaf <= as_wide;
        cost(n, 1) = std::min(as_one_leaf, as_wide);
        for (int i = 2; i <= W; ++i) cost(n, i) = std::min(cost(n, i - 1), split[i - 1]);
    }

    /// The binary nodes that become the children of the wide node standing for subtree n when it
    /// gets `slots` slots, in binary-tree order.
    void gather(std::uint32_t n, int slots, std::uint32_t* kids, int& count) {
        if (slots == 1 || binary_leaf(n)) {
            kids[count++] = n;
            return;
        }
        int left_slots = 1;
        const float split = distribute(n, slots, &left_slots);
        if (cost(n, slots - 1) <= split) return gather(n, slots - 1, kids, count);
        gather(bin_[n].index, left_slots, kids, count);
        gather(bin_[n].index + 1, slots - left_slots, kids, count);
    }

    void init_node(std::uint32_t ref) {
        WideNode<W>& n = out_.node(ref);
        for (int i = 0; i < W; ++i) {
            for (int k = 0; k < 3; ++k) n.bounds[k][i] = infinity;
            for (int k = 3; k < 6; ++k) n.bounds[k][i] = -infinity;
            n.child[i] = WideNode<W>::empty_slot;
            n.count[i] = 0;
        }
    }

    void set_child(std::uint32_t node, int slot, std::uint32_t bin_index, std::uint32_t child, std::uint32_t count) {
        const auto& b = bin_[bin_index];
        WideNode<W>& n = out_.node(node);
        for (int a = 0; a < 3; ++a) {
            n.bounds[a][slot] = b.lo[a];
            n.bounds[a + 3][slot] = b.hi[a];
        }
        n.child[slot] = child;
        n.count[slot] = count;
    }

    /// The children of the wide node standing for binary inner node `inner`, in order.
    int kids_of(std::uint32_t inner, std::uint32_t* kids) {
        int n = 0, left_slots = 1;
        distribute(inner, W, &left_slots);
        gather(bin_[inner].index, left_slots, kids, n);
        gather(bin_[inner].index + 1, W - left_slots, kids, n);
        return n;
    }
    std::uint32_t leaf_blocks(std::uint32_t b) const { return blocks_ ? (node_[b].count + 3) / 4 : 0; }
    /// Big subtrees run as parallel tasks (a node's count is known once compute_costs has run).
    bool in_parallel(std::uint32_t inner, int depth) const {
        return depth < parallel_depth && node_[inner].count >= parallel_triangles;
    }

    /// The wide subtree rooted at binary inner node `inner` (itself included): its nodes and
    /// blocks, and the units they take with their padding (a whole number of lines). Its blocks
    /// and units are stored in the node's sizes for place(), as 32 bits (they are at most the root's,
    /// which run() checks).
    struct Sizes {
        std::uint64_t nodes, blocks, units;
    };
    struct Placed {
        std::uint32_t blocks, units;  // no initialisers (NodeData)
    };
    Sizes count_sizes(std::uint32_t inner, int depth) {
        std::uint32_t kids[W];
        Sizes below[W];
        const int n = kids_of(inner, kids);
        auto count_kid = [&](int k) {
            if (!as_leaf(kids[k])) below[k] = count_sizes(kids[k], depth + 1);
        };
        if (in_parallel(inner, depth)) tbb::parallel_for(0, n, count_kid);
        else for (int k = 0; k < n; ++k) count_kid(k);
        Sizes s{1, 0, 0};
        for (int k = 0; k < n; ++k)
            if (as_leaf(kids[k])) s.blocks += leaf_blocks(kids[k]);
        s.units = Out::to_line(Out::node_units + s.blocks * Out::block_units);
        for (int k = 0; k < n; ++k) {
            if (as_leaf(kids[k])) continue;
            s.nodes += below[k].nodes;
            s.blocks += below[k].blocks;
            s.units += below[k].units;
        }
        node_[inner].sizes = {std::uint32_t(s.blocks), std::uint32_t(s.units)};
        return s;
    }

    /// Writes the wide node standing for binary inner node `inner` at unit `at`, its leaves'
    /// blocks right after it (blocks number `block` on, in slot order), then from the next line
    /// its inner children's subtrees: the depth-first order (parents before children, children
    /// in binary-tree order, a child's subtree before its next sibling) a one-by-one emission
    /// gives, with offsets from the nodes' sizes.
    void place(std::uint32_t inner, std::uint32_t at, std::uint32_t block, int depth) {
        init_node(at);
        std::uint32_t kids[W], node_at[W], block_at[W];
        const int n = kids_of(inner, kids);
        std::uint32_t next_block = block;
        std::uint64_t next_unit = at + Out::node_units;
        for (int k = 0; k < n; ++k) {
            const std::uint32_t b = kids[k];
            if (!as_leaf(b)) continue;
            set_child(at, k, b, leaf_ref(node_[b].first, node_[b].count, next_block, std::uint32_t(next_unit)), node_[b].count);
            next_block += leaf_blocks(b);
            next_unit += std::uint64_t(leaf_blocks(b)) * Out::block_units;
        }
        next_unit = out_.pad(next_unit);
        for (int k = 0; k < n; ++k) {
            const std::uint32_t b = kids[k];
            if (as_leaf(b)) continue;
            node_at[k] = std::uint32_t(next_unit);
            block_at[k] = next_block;
            next_unit += node_[b].sizes.units;
            next_block += node_[b].sizes.blocks;
            set_child(at, k, b, node_at[k], 0);
        }
        auto place_kid = [&](int k) {
            if (!as_leaf(kids[k])) place(kids[k], node_at[k], block_at[k], depth + 1);
        };
        if (in_parallel(inner, depth)) tbb::parallel_for(0, n, place_kid);
        else for (int k = 0; k < n; ++k) place_kid(k);
    }

    /// The leaf of triangles [first, first + count) in leaf order: `first` itself, or (with
    /// blocks) `first_unit`, the reference of its first block (number `first_block`), whose
    /// blocks write_blocks() fills once every leaf is placed.
    std::uint32_t leaf_ref(std::uint32_t first, std::uint32_t count, std::uint32_t first_block,
                           std::uint32_t first_unit) {
        if (!blocks_) return first;
        std::uint32_t at = first_block, unit = first_unit;
        for (std::uint32_t base = 0; base < count; base += 4, ++at, unit += Out::block_units) {
            block_first_[at] = first + base;
            block_lanes_[at] = std::uint8_t(std::min<std::uint32_t>(4, count - base));
            block_unit_[at] = unit;
        }
        return first_unit;
    }

    /// What leaf_ref() notes of each block (nothing without blocks).
    void resize_blocks(std::size_t n) {
        if (!blocks_) return;
        block_first_.resize(n);
        block_lanes_.resize(n);
        block_unit_.resize(n);
    }

    /// Every block from its triangles, read from the input through the primitive ids: one flat
    /// parallel pass, whose independent loads overlap (in place() each leaf's gathers waited on
    /// the walk of the tree: dragon_res2 build 1.04x / 1.13x at one / two threads).
    void write_blocks() {
        constexpr std::size_t prefetch_blocks = 8;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, block_first_.size(), 1024), [&](const auto& r) {
            for (std::size_t at = r.begin(); at != r.end(); ++at) {
                // The triangles are read in leaf order, scattered over the input: their loads
                // miss, and a block's work is too long for many to overlap. Prefetching both
                // lines of each triangle eight blocks ahead: the diorama built 2% faster.
                if (at + prefetch_blocks < block_first_.size()) {
                    const std::uint32_t ahead = block_first_[at + prefetch_blocks];
                    for (std::uint32_t lane = 0; lane < block_lanes_[at + prefetch_blocks]; ++lane) {
                        const char* t = reinterpret_cast<const char*>(&input_[prims_[ahead + lane]]);
                        __builtin_prefetch(t);
                        __builtin_prefetch(t + sizeof(Triangle) - 1);
                    }
                }
                TriBlock4 b{};
                const std::uint32_t first = block_first_[at];
                for (std::uint32_t lane = 0; lane < 4; ++lane) {
                    if (lane < block_lanes_[at]) {
                        const std::uint32_t prim = prims_[first + lane];
                        const Triangle& t = input_[prim];
                        // Edge form: the same float subtractions as intersect_moller_trumbore's.
                        const Vec3 v[3] = {t.p0, edges_ ? t.p1 - t.p0 : t.p1, edges_ ? t.p2 - t.p0 : t.p2};
                        for (int k = 0; k < 3; ++k)
                            for (int a = 0; a < 3; ++a) b.p[3 * k + a][lane] = v[k][a];
                        b.prim[lane] = prim;
                    } else {
                        b.prim[lane] = invalid_prim;
                    }
                }
                out_.block(block_unit_[at]) = b;
            }
        });
    }

    const BinaryNodes& bin_;
    Out& out_;  ///< every node written by place(), every block by write_blocks() (UnitArena)
    bool blocks_;
    bool edges_;
    std::span<const Triangle> input_;  ///< the triangles as given (primitive-id order)
    const LeafPrimIds& prims_;
    CollapseCosts costs_;
    static constexpr int cost_parallel_depth = 8;  ///< compute_costs: tasks in the top levels only,
    static constexpr std::size_t cost_parallel_nodes = 8192;  ///< of binary trees this big
    static constexpr int parallel_depth = 16;             ///< place(): tasks only in the top levels...
    static constexpr std::uint32_t parallel_triangles = 4096;  ///< ...and for big subtrees (place)
    /// Per binary node, in one record: one array rather than five, as apart all but the costs
    /// were under 2 MiB and took 4 KiB pages, about 2.3 us a fault on this machine (some 290
    /// faults on the diorama); together they reach 2 MiB from about 40k binary nodes (some 60k
    /// triangles at W = 8) and take huge pages (performance.md part 20).
    struct NodeData {  // no initialisers: node_ is sized without a zeroing pass
        float cost[W];              ///< cost(n, slots) at slots - 1
        std::uint32_t first, count;  ///< its subtree's triangles
        Placed sizes;               ///< for a node placed as a wide node: its wide subtree
        std::uint8_t leaf;          ///< as_leaf(n)
    };
    bvh::UninitVector<NodeData> node_;
    bvh::UninitVector<std::uint32_t> block_first_;     ///< per block: its first triangle in leaf order
    bvh::UninitVector<std::uint8_t> block_lanes_;      ///< per block: its triangles (1..4)
    bvh::UninitVector<std::uint32_t> block_unit_;      ///< per block: its reference
    double root_area_ = 0.0;
    std::size_t node_count_ = 0;
};

/// nodes (inner + leaf), leaves, max_depth and sah_cost (DESIGN.md s.3) of the wide tree. An
/// inner node's box is the one its parent stores (the root's: the union of its children). The
/// subtrees of the root's children are walked as parallel tasks (the dragon's walk took 4 ms
/// on one thread) and summed in slot order, so the result does not depend on the threads.
template <int W>
void wide_tree_stats(const WideBvh& bvh, AccelStats& stats) {
    stats.nodes = stats.leaves = stats.max_depth = 0;
    stats.sah_cost = 0.0;
    if (bvh.node_count() == 0) return;
    auto node = [&](std::uint32_t ref) -> const WideNode<W>& { return bvh.node<W>(ref); };
    auto child_box = [&](const WideNode<W>& n, int i) {
        return BBox{{n.bounds[0][i], n.bounds[1][i], n.bounds[2][i]}, {n.bounds[3][i], n.bounds[4][i], n.bounds[5][i]}};
    };
    BBox root;
    for (int i = 0; i < W; ++i)
        if (!node(0).is_empty(i)) root.extend(child_box(node(0), i));
    const double root_area = root.surface_area();
    auto rel = [&](const BBox& b) { return root_area > 0.0 ? b.surface_area() / root_area : 1.0; };
    struct Tally {
        double cost = 0.0;
        std::uint64_t nodes = 0, leaves = 0, max_depth = 0;
    };
    struct Item {
        std::uint32_t node, depth;
    };
    // The slots of node `start` (at depth `depth`) and of every inner node below it; `descend`
    // false: of `start` only.
    auto walk = [&](std::uint32_t start, std::uint32_t depth, bool descend) {
        Tally t;
        std::vector<Item> stack{{start, depth}};
        while (!stack.empty()) {
            const Item item = stack.back();
            stack.pop_back();
            const WideNode<W>& n = node(item.node);
            t.max_depth = std::max<std::uint64_t>(t.max_depth, item.depth);
            for (int i = 0; i < W; ++i) {
                if (n.is_empty(i)) continue;
                t.nodes++;
                if (n.is_leaf(i)) {
                    t.leaves++;
                    t.max_depth = std::max<std::uint64_t>(t.max_depth, item.depth + 1);
                    t.cost += rel(child_box(n, i)) * double(n.count[i]);
                } else {
                    t.cost += rel(child_box(n, i));
                    if (descend) stack.push_back({n.child[i], item.depth + 1});
                }
            }
        }
        return t;
    };
    const Tally top = walk(0, 0, false);
    Tally below[W];
    tbb::parallel_for(0, W, [&](int i) {
        if (!node(0).is_empty(i) && !node(0).is_leaf(i)) below[i] = walk(node(0).child[i], 1, true);
    });
    double cost = 1.0 + top.cost;  // the root, then its slots, then the subtrees in slot order
    stats.nodes = 1 + top.nodes;
    stats.leaves = top.leaves;
    stats.max_depth = top.max_depth;
    for (const Tally& t : below) {
        cost += t.cost;
        stats.nodes += t.nodes;
        stats.leaves += t.leaves;
        stats.max_depth = std::max(stats.max_depth, t.max_depth);
    }
    stats.sah_cost = cost;
}

}  // namespace

WideBvh::WideBvh(std::span<const Triangle> triangles, const BuildOptions& options) {
    options.validate();
    width_ = resolve_bvh_width(options);
    if (width_ != 4 && width_ != 8)
        throw InvalidArgument("WideBvh needs width 4 or 8, not " + std::to_string(width_));
    isa_ = resolve_simd_isa(options.isa);
    const auto start = std::chrono::steady_clock::now();
    // The builder's tree itself where its leaves are in order (no flattening pass).
    // SIMD leaves hold their triangles' coordinates themselves: no leaf-order copy for them
    // (36 bytes a triangle), the collapse reads the input through the primitive ids.
    block_leaves_ = isa_ != SimdIsa::scalar;
    bvh::BinaryBuild built = bvh::build_binary(triangles, options, /*keep_tree=*/true, /*leaf_triangles=*/!block_leaves_);
    triangles_ = std::move(built.triangles);
    prim_ids_ = std::move(built.prim_ids);

    edge_blocks_ = block_leaves_ && options.triangle_test == TriangleTest::moller_trumbore;
    build_threads_ = options.threads;
    const CollapseCosts costs;
    // The collapse runs its big subtrees in parallel too, on the build's threads, and writes the
    // nodes straight into node_storage_.
    auto collapse = [&]<int W>() {
        UnitArena<W, decltype(node_storage_)> out(node_storage_);
        bvh::run_on_threads(options.threads, [&] {
            auto run = [&](const auto& binary) {
                Collapser<W, decltype(out), std::decay_t<decltype(binary)>> c(binary, out, block_leaves_, edge_blocks_,
                                                                              triangles, prim_ids_, costs);
                c.run();
                node_count_ = c.node_count();
                block_count_ = c.block_count();
            };
            if (!built.tree.nodes.empty()) run(built.tree.nodes);
            else run(built.nodes);
        });
        built.nodes = {};
        built.tree = {};
    };
    if (width_ == 4) collapse.template operator()<4>();
    else collapse.template operator()<8>();

    stats_.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    stats_.accel = "bvh";
    stats_.builder = options.builder;
    stats_.triangles = triangles.size();
    stats_.degenerate = built.degenerate;
    stats_.references = built.references;
    stats_.width = width_;
    stats_.isa = to_string(isa_);
    stats_.bytes = storage_bytes() + triangles_.size() * sizeof(Triangle) + prim_ids_.size() * sizeof(std::uint32_t);

    KernelSet k;
    switch (isa_) {
        case SimdIsa::avx512: k = bvh::wide_kernels_avx512(width_, options.triangle_test); break;
        case SimdIsa::avx2: k = bvh::wide_kernels_avx2(width_, options.triangle_test); break;
        default: k = bvh::wide_kernels_scalar(width_, options.triangle_test); break;
    }
    intersect_fn_ = k.intersect;
    occluded_fn_ = k.occluded;
    counted_fn_ = k.counted;
    intersect_from_fn_ = k.intersect_from;
    occluded_from_fn_ = k.occluded_from;
    BOXWOOD_CHECK(intersect_fn_ && occluded_fn_ && counted_fn_ && intersect_from_fn_ && occluded_from_fn_);
    switch (isa_) {
        case SimdIsa::avx512: packet_ = bvh::packet_kernels_avx512(width_, options.triangle_test); break;
        case SimdIsa::avx2: packet_ = bvh::packet_kernels_avx2(width_, options.triangle_test); break;
        default: packet_ = bvh::packet_kernels_scalar(width_, options.triangle_test); break;
    }
    BOXWOOD_CHECK(packet_.intersect8 && packet_.occluded8 && packet_.intersect16 && packet_.occluded16);
}

AccelStats WideBvh::stats() const {
    if (!tree_stats_once_) return stats_;  // a moved-from tree
    // On the build's threads, and isolated: a caller inside a TBB task waits on the walk's loop
    // without picking up outer tasks, one of which could call stats() again and block on the flag.
    std::call_once(*tree_stats_once_, [&] {
        bvh::run_on_threads(build_threads_, [&] {
            tbb::this_task_arena::isolate([&] {
                if (width_ == 4) wide_tree_stats<4>(*this, stats_);
                else wide_tree_stats<8>(*this, stats_);
            });
        });
    });
    return stats_;
}

void WideBvh::intersect_packet(std::span<const Ray> rays, std::uint32_t active, std::span<Hit> hits) const {
    BOXWOOD_CHECK(rays.size() <= std::size_t(max_packet_rays) && hits.size() >= rays.size());
    if (rays.empty()) return;
    const PacketIntersectFn fn = rays.size() <= 8 ? packet_.intersect8 : packet_.intersect16;
    fn(*this, rays.data(), int(rays.size()), active, hits.data());
}

std::uint32_t WideBvh::occluded_packet(std::span<const Ray> rays, std::uint32_t active) const {
    BOXWOOD_CHECK(rays.size() <= std::size_t(max_packet_rays));
    if (rays.empty()) return 0;
    const PacketOccludedFn fn = rays.size() <= 8 ? packet_.occluded8 : packet_.occluded16;
    return fn(*this, rays.data(), int(rays.size()), active);
}

}  // namespace boxwood
