#include "boxwood/accel/bvh/wide_bvh.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "boxwood/core/check.h"
#include "boxwood/core/error.h"
#include "build_binary.h"
#include "builders/build_tree.h"
#include "wide/wide_kernels.h"

namespace boxwood {

namespace {

BBox box_of(const BvhNode& n) { return {{n.lo[0], n.lo[1], n.lo[2]}, {n.hi[0], n.hi[1], n.hi[2]}}; }

/// Collapses the flattened binary tree into W-wide nodes. Each wide node starts from a binary
/// inner node's two children and repeatedly opens the inner child of largest surface area
/// (the one a random ray is most likely to enter, so opening it saves the most SAH cost)
/// until it has W children or only leaves are left. Child order within a node follows the
/// binary tree's order; nodes are emitted depth-first, parents before children.
template <int W>
class Collapser {
public:
    /// With `blocks`, leaves reference TriBlock4s made from `tris`/`prims` (leaf order).
    Collapser(const BvhNodeArray& bin, std::vector<WideNode<W>>& out,
              std::vector<TriBlock4, AlignedAllocator<TriBlock4, 64>>* blocks, const std::vector<Triangle>& tris,
              const std::vector<std::uint32_t>& prims)
        : bin_(bin), out_(out), blocks_(blocks), tris_(tris), prims_(prims) {}

    void run() {
        if (bin_.empty()) return;
        out_.reserve(bin_.size() / (W - 1) + 1);  // a wide node stands for up to W - 1 binary inner nodes
        if (blocks_) blocks_->reserve(tris_.size() / 2 + 1);
        if (bin_[0].is_leaf()) {  // one leaf: a root with a single child
            const std::uint32_t root = new_node();
            set_child(root, 0, 0, leaf_ref(bin_[0]), bin_[0].count());
            return;
        }
        emit(0);
    }

private:
    std::uint32_t new_node() {
        WideNode<W> n;
        for (int i = 0; i < W; ++i) {
            for (int k = 0; k < 3; ++k) n.bounds[k][i] = infinity;
            for (int k = 3; k < 6; ++k) n.bounds[k][i] = -infinity;
            n.child[i] = WideNode<W>::empty_slot;
            n.count[i] = 0;
        }
        out_.push_back(n);
        return std::uint32_t(out_.size() - 1);
    }

    void set_child(std::uint32_t node, int slot, std::uint32_t bin_index, std::uint32_t child, std::uint32_t count) {
        const BvhNode& b = bin_[bin_index];
        WideNode<W>& n = out_[node];
        for (int a = 0; a < 3; ++a) {
            n.bounds[a][slot] = b.lo[a];
            n.bounds[a + 3][slot] = b.hi[a];
        }
        n.child[slot] = child;
        n.count[slot] = count;
    }

    /// Emits the wide node standing for binary inner node `inner`; returns its index.
    std::uint32_t emit(std::uint32_t inner) {
        const std::uint32_t me = new_node();
        std::uint32_t kids[W];
        int n = 2;
        kids[0] = bin_[inner].index;
        kids[1] = bin_[inner].index + 1;
        while (n < W) {
            int best = -1;
            double best_area = -1.0;
            for (int k = 0; k < n; ++k) {
                if (bin_[kids[k]].is_leaf()) continue;
                const double area = box_of(bin_[kids[k]]).surface_area();
                if (area > best_area) best_area = area, best = k;
            }
            if (best < 0) break;
            const std::uint32_t first = bin_[kids[best]].index;
            for (int k = n; k > best + 1; --k) kids[k] = kids[k - 1];
            kids[best] = first;
            kids[best + 1] = first + 1;
            ++n;
        }
        for (int k = 0; k < n; ++k) {
            const BvhNode& b = bin_[kids[k]];
            if (b.is_leaf()) {
                set_child(me, k, kids[k], leaf_ref(b), b.count());
            } else {
                const std::uint32_t child = emit(kids[k]);  // may reallocate out_: index, not reference
                set_child(me, k, kids[k], child, 0);
            }
        }
        return me;
    }

    /// The leaf's first triangle, or (with blocks) its first block, made here.
    std::uint32_t leaf_ref(const BvhNode& leaf) {
        if (!blocks_) return leaf.index;
        const auto first_block = std::uint32_t(blocks_->size());
        for (std::uint32_t base = 0; base < leaf.count(); base += 4) {
            TriBlock4 b{};
            for (int lane = 0; lane < 4; ++lane) {
                const std::uint32_t i = base + std::uint32_t(lane);
                if (i < leaf.count()) {
                    const Triangle& t = tris_[leaf.index + i];
                    const Vec3* v[3] = {&t.p0, &t.p1, &t.p2};
                    for (int k = 0; k < 3; ++k)
                        for (int a = 0; a < 3; ++a) b.p[3 * k + a][lane] = (*v[k])[a];
                    b.tri[lane] = leaf.index + i;
                    b.prim[lane] = prims_[leaf.index + i];
                } else {
                    b.tri[lane] = b.prim[lane] = invalid_prim;
                }
            }
            blocks_->push_back(b);
        }
        return first_block;
    }

    const BvhNodeArray& bin_;
    std::vector<WideNode<W>>& out_;
    std::vector<TriBlock4, AlignedAllocator<TriBlock4, 64>>* blocks_;
    const std::vector<Triangle>& tris_;
    const std::vector<std::uint32_t>& prims_;
};

/// nodes (inner + leaf), leaves, max_depth and sah_cost (DESIGN.md s.3) of the wide tree. An
/// inner node's box is the one its parent stores (the root's: the union of its children).
template <int W>
void wide_tree_stats(const std::vector<WideNode<W>>& nodes, AccelStats& stats) {
    stats.nodes = stats.leaves = stats.max_depth = 0;
    stats.sah_cost = 0.0;
    if (nodes.empty()) return;
    auto child_box = [&](const WideNode<W>& n, int i) {
        return BBox{{n.bounds[0][i], n.bounds[1][i], n.bounds[2][i]}, {n.bounds[3][i], n.bounds[4][i], n.bounds[5][i]}};
    };
    BBox root;
    for (int i = 0; i < W; ++i)
        if (!nodes[0].is_empty(i)) root.extend(child_box(nodes[0], i));
    const double root_area = root.surface_area();
    auto rel = [&](const BBox& b) { return root_area > 0.0 ? b.surface_area() / root_area : 1.0; };
    struct Item {
        std::uint32_t node, depth;
    };
    std::vector<Item> stack{{0, 0}};
    double cost = 1.0;  // the root
    stats.nodes = 1;
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        const WideNode<W>& n = nodes[item.node];
        stats.max_depth = std::max<std::uint64_t>(stats.max_depth, item.depth);
        for (int i = 0; i < W; ++i) {
            if (n.is_empty(i)) continue;
            stats.nodes++;
            if (n.is_leaf(i)) {
                stats.leaves++;
                stats.max_depth = std::max<std::uint64_t>(stats.max_depth, item.depth + 1);
                cost += rel(child_box(n, i)) * double(n.count[i]);
            } else {
                cost += rel(child_box(n, i));
                stack.push_back({n.child[i], item.depth + 1});
            }
        }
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
    bvh::BinaryBuild built = bvh::build_binary(triangles, options);
    triangles_ = std::move(built.triangles);
    prim_ids_ = std::move(built.prim_ids);

    auto store = [&](const auto& wide) {
        using Node = typename std::decay_t<decltype(wide)>::value_type;
        static_assert(sizeof(Node) % sizeof(Line) == 0);
        node_count_ = wide.size();
        node_storage_.resize(wide.size() * (sizeof(Node) / sizeof(Line)));
        if (!wide.empty()) std::memcpy(node_storage_.data(), wide.data(), wide.size() * sizeof(Node));
        wide_tree_stats(wide, stats_);
    };
    block_leaves_ = isa_ != SimdIsa::scalar;
    auto* blocks = block_leaves_ ? &blocks_ : nullptr;
    if (width_ == 4) {
        std::vector<WideNode<4>> wide;
        Collapser<4>(built.nodes, wide, blocks, triangles_, prim_ids_).run();
        store(wide);
    } else {
        std::vector<WideNode<8>> wide;
        Collapser<8>(built.nodes, wide, blocks, triangles_, prim_ids_).run();
        store(wide);
    }
    built.nodes = {};

    stats_.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    stats_.accel = "bvh";
    stats_.builder = options.builder;
    stats_.triangles = triangles.size();
    stats_.degenerate = built.degenerate;
    stats_.width = width_;
    stats_.isa = to_string(isa_);
    stats_.bytes = node_storage_.size() * sizeof(Line) + triangles_.size() * sizeof(Triangle) +
                   prim_ids_.size() * sizeof(std::uint32_t) + blocks_.size() * sizeof(TriBlock4);

    KernelSet k;
    switch (isa_) {
        case SimdIsa::avx512: k = bvh::wide_kernels_avx512(width_, options.triangle_test); break;
        case SimdIsa::avx2: k = bvh::wide_kernels_avx2(width_, options.triangle_test); break;
        default: k = bvh::wide_kernels_scalar(width_, options.triangle_test); break;
    }
    intersect_fn_ = k.intersect;
    occluded_fn_ = k.occluded;
    counted_fn_ = k.counted;
    if (options.triangle_test == TriangleTest::watertight) {
        switch (isa_) {
            case SimdIsa::avx512: packet_ = bvh::packet_kernels_avx512(width_); break;
            case SimdIsa::avx2: packet_ = bvh::packet_kernels_avx2(width_); break;
            default: packet_ = bvh::packet_kernels_scalar(width_); break;
        }
    }
}

void WideBvh::intersect_packet(std::span<const Ray> rays, std::uint32_t active, std::span<Hit> hits) const {
    BOXWOOD_CHECK(rays.size() <= std::size_t(max_packet_rays) && hits.size() >= rays.size());
    if (rays.empty()) return;
    const PacketIntersectFn fn = rays.size() <= 8 ? packet_.intersect8 : packet_.intersect16;
    if (!fn) return Accel::intersect_packet(rays, active, hits);
    fn(*this, rays.data(), int(rays.size()), active, hits.data());
}

std::uint32_t WideBvh::occluded_packet(std::span<const Ray> rays, std::uint32_t active) const {
    BOXWOOD_CHECK(rays.size() <= std::size_t(max_packet_rays));
    if (rays.empty()) return 0;
    const PacketOccludedFn fn = rays.size() <= 8 ? packet_.occluded8 : packet_.occluded16;
    if (!fn) return Accel::occluded_packet(rays, active);
    return fn(*this, rays.data(), int(rays.size()), active);
}

}  // namespace boxwood
