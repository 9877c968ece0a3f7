// Spatial-split BVH builder (Stich, Friedrich, Dietrich 2009, "Spatial splits in bounding volume
// hierarchies"). Every node compares the best binned object split (references go whole to one
// side, by centroid) with, where the object split's children overlap by more than alpha of the
// root's area, the best binned spatial split: a plane that cuts the references straddling it in
// two, each half bounded by the triangle's part on that side (split_reference.h). Straddlers
// that are cheaper whole on one side stay whole ("reference unsplitting"). The references live
// in one array of floor(budget x n) slots; a node owns a range of it and hands the free slots
// to its children in proportion to their SAH weights (area x references), so duplication stops
// where a node's range is full, memory is bounded up front, and the tree depends on nothing but
// the input (children build as parallel tasks, oneTBB; the result is the same at any thread
// count).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include "builders/build_tree.h"
#include "builders/split_reference.h"

namespace boxwood::bvh {

namespace {

constexpr int max_bins = 256;  // BuildOptions::validate() enforces bins <= 256
constexpr std::uint32_t parallel_task_threshold = 4096;  // build children as tasks above this
/// Spatial bins per axis (at most; small nodes use fewer). Every straddling reference is
/// clipped once per plane it crosses, so this sets the build time; 16 is Embree's choice too.
constexpr int spatial_bins = 16;
constexpr std::uint32_t parallel_binning_threshold = 1u << 14;  // spatial binning in parallel above this

/// One reference: a primitive and the box of the part of it this reference stands for.
struct Ref {
    BBox box;
    std::uint32_t prim = 0;
    Vec3 centroid() const { return box.center(); }
    /// The box as SIMD rows, each one load of 16 bytes: hi's lane 3 holds `prim`'s bits (SimdBox
    /// ignores lane 3; Float4::load reads bytes, as _mm_loadu_ps does, or by memcpy).
    SimdBox simd_box() const { return {simd::Float4::load(&box.lo.x), simd::Float4::load(&box.hi.x)}; }
};
static_assert(offsetof(Ref, prim) == sizeof(BBox), "simd_box() reads prim as hi's lane 3");

/// Half the surface area (the SAH only compares ratios), in double.
double half_area(const BBox& b) { return 0.5 * b.surface_area(); }

struct ObjectSplit {
    int axis = -1;
    int bin = 0;
    double cost = std::numeric_limits<double>::infinity();
    BBox left, right;
};

struct SpatialSplit {
    int axis = -1;
    int bins = 0;
    int bin = 0;  ///< the plane is planes[bin]: bins [0, bin) go left
    double cost = std::numeric_limits<double>::infinity();
    BBox left, right;
    std::uint32_t left_count = 0, right_count = 0;  ///< straddlers counted on both sides
};

/// Centroid binning of one node: bin = floor((c - lo) * scale), clamped (as in binned-sah).
struct CentroidBins {
    Vec3 lo;
    float scale[3] = {0, 0, 0};
    int bins = 0;
    int bin(const Vec3& c, int axis) const {
        return simd::truncate_clamped((c[axis] - lo[axis]) * scale[axis], 0, bins - 1);  // NaN, inf: 0
    }
};

/// The spatial bins of one node on one axis: planes[b] is bin b's lower plane (planes[0] the
/// node's lower face). bin(x) is the last bin whose lower plane is <= x, computed from the
/// planes themselves so binning and partitioning agree on every coordinate.
struct SpatialBins {
    float planes[spatial_bins + 1];
    float lo = 0, inv_width = 0;
    int bins = 0;
    SpatialBins(const BBox& box, int axis, int bin_count) : bins(bin_count) {
        lo = box.lo[axis];
        const double extent = double(box.hi[axis]) - double(box.lo[axis]);
        for (int b = 0; b <= bins; ++b) planes[b] = float(double(lo) + extent * b / bins);
        // At most FLT_MAX: bins over a few denormals of extent does not fit a float, and a
        // double-to-float conversion out of range is undefined (bin() then corrects the guess).
        inv_width = extent > 0 ? float(std::min(bins / extent, double(std::numeric_limits<float>::max()))) : 0.0f;
    }
    int bin(float x) const {
        int b = simd::truncate_clamped((x - lo) * inv_width, 0, bins - 1);  // a guess the planes correct
        while (b > 0 && x < planes[b]) --b;
        while (b + 1 < bins && x >= planes[b + 1]) ++b;
        return b;
    }
};

/// Spatial bins of one axis: the pieces' boxes, and how many references start (enter) and end
/// (leave) in each bin.
struct SpatialBinning {
    SimdBox box[spatial_bins];
    SpatialBinning() { std::fill(box, box + spatial_bins, SimdBox::empty()); }
    std::uint32_t enter[spatial_bins] = {};
    std::uint32_t leave[spatial_bins] = {};
};

class SbvhBuilder {
public:
    SbvhBuilder(const BuildInput& in, BuildTree& tree) : in_(in), tree_(tree) {}

    void build() {
        const std::size_t n = in_.boxes.size();
        if (n == 0) return;
        // At least n slots; floor(budget x n) in all (budget >= 1 is validated), and few enough
        // that node indices (up to 2 x slots) stay 32-bit.
        const std::size_t capacity = std::max<std::size_t>(
            n, std::min<std::size_t>(std::size_t(double(in_.sbvh_budget) * double(n)), std::size_t(1) << 31));
        refs_.resize(capacity);
        BBox root;
        for (std::size_t i = 0; i < n; ++i) {
            refs_[i] = {in_.boxes[i], std::uint32_t(i)};
            root.extend(in_.boxes[i]);
        }
        alpha_area_ = sbvh_alpha * half_area(root);
        tree_.nodes.resize(2 * capacity - 1);  // a binary tree over at most `capacity` references
        next_node_.store(1);
        build_node(0, 0, std::uint32_t(n), std::uint32_t(capacity), 0);
        tree_.nodes.resize(next_node_.load());
        tree_.nodes.shrink_to_fit();
        tree_.prim_order.resize(capacity);
        for (std::size_t i = 0; i < capacity; ++i) tree_.prim_order[i] = refs_[i].prim;
    }

private:
    const Triangle& triangle(std::uint32_t prim) const { return in_.triangle(prim); }

    double cost(double node_area, double left_weighted, std::size_t count) const {
        if (node_area <= 0.0) return in_.traversal_cost + in_.intersection_cost * 0.5 * double(count);
        return in_.traversal_cost + in_.intersection_cost * left_weighted / node_area;
    }

    /// Best bin boundary of the centroid bins over refs_[begin, end), on all three axes.
    [[gnu::noinline]] ObjectSplit find_object_split(const CentroidBins& cb, std::uint32_t begin, std::uint32_t end,
                                  double node_area) const {
        const int bins = cb.bins;
        // SIMD boxes, left uninitialised but for the bins in use (4 to 32 in most nodes, where
        // BBox's initialisers would fill all max_bins of each axis).
        SimdBox box[3][max_bins];
        std::uint32_t count[3][max_bins];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < bins; ++b) box[a][b] = SimdBox::empty(), count[a][b] = 0;
        for (std::uint32_t i = begin; i < end; ++i) {
            const Vec3 c = refs_[i].centroid();
            const SimdBox r = refs_[i].simd_box();
            for (int a = 0; a < 3; ++a) {
                const int b = cb.bin(c, a);
                box[a][b].extend(r);
                count[a][b]++;
            }
        }
        ObjectSplit best;
        const std::uint32_t total = end - begin;
        for (int a = 0; a < 3; ++a) {
            if (cb.scale[a] == 0.0f) continue;  // every centroid has the same coordinate
            double right_area[max_bins];  // the suffix boxes' areas; the best one's box is made below
            BBox acc;
            for (int b = bins - 1; b > 0; --b) right_area[b] = half_area(acc.extend(box[a][b].to_bbox()));
            BBox prefix;
            std::uint32_t left_count = 0;
            for (int b = 1; b < bins; ++b) {
                prefix.extend(box[a][b - 1].to_bbox());
                left_count += count[a][b - 1];
                if (left_count == 0 || left_count == total) continue;
                const double c = cost(node_area, half_area(prefix) * left_count + right_area[b] * (total - left_count),
                                      total);
                if (c < best.cost) best = {a, b, c, prefix, {}};
            }
        }
        // The best split's right box, unioned in the sweep's order (so the same box).
        if (best.axis >= 0)
            for (int b = bins - 1; b >= best.bin; --b) best.right.extend(box[best.axis][b].to_bbox());
        return best;
    }

    /// Chops every reference of refs_[begin, end) at the planes of `sb` it straddles (on axis a)
    /// and bins the pieces; large nodes in parallel (unions and sums: the same at any split).
    SpatialBinning bin_spatially(const SpatialBins& sb, int a, std::uint32_t begin, std::uint32_t end) const {
        auto body = [&](const tbb::blocked_range<std::uint32_t>& range, SpatialBinning acc) {
            SimdBox pieces[spatial_bins];  // chop_reference_simd sets the ones it fills
            for (std::uint32_t i = range.begin(); i != range.end(); ++i) {
                const Ref& r = refs_[i];
                const int first = sb.bin(r.box.lo[a]), last = sb.bin(r.box.hi[a]);
                acc.enter[first]++;
                acc.leave[last]++;
                if (first == last) {
                    acc.box[first].extend(r.simd_box());
                    continue;
                }
                chop_reference_simd(triangle(r.prim), r.simd_box(), a, sb.planes, first, last, pieces);
                for (int b = first; b <= last; ++b) acc.box[b].extend(pieces[b]);
            }
            return acc;
        };
        if (end - begin < parallel_binning_threshold) return body({begin, end}, SpatialBinning{});
        return tbb::parallel_reduce(
            tbb::blocked_range<std::uint32_t>(begin, end, 4096), SpatialBinning{}, body,
            [&](SpatialBinning x, const SpatialBinning& y) {
                for (int b = 0; b < sb.bins; ++b) {
                    x.box[b].extend(y.box[b]);
                    x.enter[b] += y.enter[b];
                    x.leave[b] += y.leave[b];
                }
                return x;
            });
    }

    /// Best plane of the spatial bins over the node's box on all three axes. Each reference is
    /// chopped at every plane it straddles; its pieces extend the bins they fall in, and it
    /// enters the count of its first bin and leaves from its last.
    [[gnu::noinline]] SpatialSplit find_spatial_split(const BBox& node_box, int bins, std::uint32_t begin,
                                                      std::uint32_t end, double node_area) const {
        SpatialSplit best;
        for (int a = 0; a < 3; ++a) {
            if (!(node_box.hi[a] > node_box.lo[a])) continue;
            const SpatialBins sb(node_box, a, bins);
            const SpatialBinning binned = bin_spatially(sb, a, begin, end);
            BBox box[spatial_bins];
            for (int b = 0; b < bins; ++b) box[b] = binned.box[b].to_bbox();
            const std::uint32_t* leave = binned.leave;
            const std::uint32_t* enter = binned.enter;
            BBox suffix[spatial_bins];
            std::uint32_t right_count[spatial_bins];
            BBox acc;
            std::uint32_t leaving = 0;
            for (int b = bins - 1; b > 0; --b) {
                suffix[b] = acc.extend(box[b]);
                right_count[b] = leaving += leave[b];
            }
            BBox prefix;
            std::uint32_t left_count = 0;
            for (int b = 1; b < bins; ++b) {
                prefix.extend(box[b - 1]);
                left_count += enter[b - 1];
                // Planes strictly inside the node only, with references on both sides.
                if (!(sb.planes[b] > node_box.lo[a] && sb.planes[b] < node_box.hi[a])) continue;
                if (left_count == 0 || right_count[b] == 0) continue;
                const double c = cost(node_area,
                                      half_area(prefix) * left_count + half_area(suffix[b]) * right_count[b],
                                      left_count + right_count[b]);
                if (c < best.cost) best = {a, bins, b, c, prefix, suffix[b], left_count, right_count[b]};
            }
        }
        return best;
    }

    /// Children's slot ranges: left [begin, begin + left_slots), right the rest up to end_slot.
    /// The free slots are shared in proportion to wl : wr, the children's SAH weights (area x
    /// references: a big box with few references is where long triangles are, and Sibenik's
    /// cost at budget 1.3 fell from 14.4 to 13.4 against shares by count), or by count when a
    /// weight is 0 or not given.
    static std::uint32_t left_slots(std::uint32_t begin, std::uint32_t end_slot, std::uint32_t nl, std::uint32_t nr,
                                    double wl = -1, double wr = -1) {
        const std::uint64_t free = std::uint64_t(end_slot - begin) - nl - nr;
        if (wl > 0 && wr > 0) return nl + std::uint32_t(double(free) * (wl / (wl + wr)));
        return nl + std::uint32_t(free * nl / (std::uint64_t(nl) + nr));
    }

    /// Partitions the node's references by centroid bin (whole references), then moves the
    /// right ones up to leave the left child its share of free slots. Returns the left count.
    template <typename GoesLeft>
    std::uint32_t partition_whole(std::uint32_t begin, std::uint32_t end, std::uint32_t end_slot, GoesLeft goes_left,
                                  std::uint32_t& right_begin, double al, double ar) {
        Ref* refs = refs_.data();
        Ref* mid = std::partition(refs + begin, refs + end, goes_left);
        const auto nl = std::uint32_t(mid - refs) - begin, nr = end - begin - nl;
        right_begin = begin + left_slots(begin, end_slot, nl, nr, al * nl, ar * nr);
        std::copy_backward(mid, refs + end, refs + right_begin + nr);
        return nl;
    }

    /// Distributes the node's references to the spatial split's sides, chopping straddlers
    /// (or keeping them whole on the cheaper side). False (and nothing changed) if a side
    /// would be empty.
    [[gnu::noinline]] bool partition_spatial(const BBox& node_box, const SpatialSplit& s, std::uint32_t begin, std::uint32_t end,
                           std::uint32_t end_slot, std::uint32_t& left_count, std::uint32_t& right_begin,
                           std::uint32_t& right_count) {
        const int a = s.axis;
        const SpatialBins sb(node_box, a, s.bins);
        const float pos = sb.planes[s.bin];
        const double al = half_area(s.left), ar = half_area(s.right);
        const double nl = s.left_count, nr = s.right_count;
        const double split_cost = al * nl + ar * nr;
        std::vector<Ref> node(refs_.begin() + begin, refs_.begin() + end), right;
        right.reserve(s.right_count);
        std::uint32_t out = begin;
        for (const Ref& r : node) {
            const int first = sb.bin(r.box.lo[a]), last = sb.bin(r.box.hi[a]);
            if (last < s.bin) {
                refs_[out++] = r;
            } else if (first >= s.bin) {
                right.push_back(r);
            } else {
                const double whole_left = half_area(merge(s.left, r.box)) * nl + ar * (nr - 1);
                const double whole_right = al * (nl - 1) + half_area(merge(s.right, r.box)) * nr;
                if (whole_left < split_cost && whole_left <= whole_right) {
                    refs_[out++] = r;
                } else if (whole_right < split_cost) {
                    right.push_back(r);
                } else {
                    const auto [lb, rb] = split_reference(triangle(r.prim), r.box, a, pos);
                    if (!lb.is_empty()) refs_[out++] = {lb, r.prim};
                    if (!rb.is_empty()) right.push_back({rb, r.prim});
                }
            }
        }
        left_count = out - begin;
        right_count = std::uint32_t(right.size());
        if (left_count == 0 || right_count == 0) {
            std::copy(node.begin(), node.end(), refs_.begin() + begin);
            return false;
        }
        right_begin = begin + left_slots(begin, end_slot, left_count, right_count, al * left_count, ar * right_count);
        std::copy(right.begin(), right.end(), refs_.begin() + right_begin);
        return true;
    }

    std::uint32_t make_leaf(std::uint32_t node_index, std::uint32_t begin, std::uint32_t end) {
        tree_.nodes[node_index].set_leaf(begin, end - begin);
        return end;
    }

    /// Builds the node over refs_[begin, end), owning slots [begin, end_slot). Returns the end
    /// of the slots its subtree uses (the rest, up to end_slot, is free).
    std::uint32_t build_node(std::uint32_t node_index, std::uint32_t begin, std::uint32_t end, std::uint32_t end_slot,
                    int depth) {
        BBox box, centroids;
        for (std::uint32_t i = begin; i < end; ++i) {
            box.extend(refs_[i].box);
            centroids.extend(refs_[i].centroid());
        }
        tree_.nodes[node_index].set_box(box);
        const std::uint32_t count = end - begin;
        if (count <= std::uint32_t(std::max(1, in_.leaf_size))) return make_leaf(node_index, begin, end);

        const double node_area = half_area(box);
        ObjectSplit object;
        SpatialSplit spatial;
        // Small nodes use fewer bins (as binned-sah does), for both kinds of split.
        CentroidBins cb{centroids.lo, {0, 0, 0}, std::min(in_.bins, std::max(4, int(count)))};
        if (depth < sah_depth_limit) {
            for (int a = 0; a < 3; ++a) {
                const float extent = centroids.hi[a] - centroids.lo[a];
                cb.scale[a] = extent > 0.0f ? float(cb.bins) * (1.0f - 1e-6f) / extent : 0.0f;
            }
            object = find_object_split(cb, begin, end, node_area);
            // Spatial splits where the object split leaves overlapping children (or found none),
            // and only if the node's slots can hold every straddler twice.
            const BBox overlap = intersect_boxes(object.left, object.right);
            if (object.axis < 0 || half_area(overlap) > alpha_area_) {
                spatial = find_spatial_split(box, std::min(cb.bins, spatial_bins), begin, end, node_area);
                if (spatial.axis >= 0 && std::uint64_t(spatial.left_count) + spatial.right_count > end_slot - begin)
                    spatial = {};
            }
        }
        const double best_cost = std::min(object.cost, spatial.cost);
        const double leaf_cost = in_.intersection_cost * double(count);
        if (count <= std::uint32_t(sah_max_leaf_size) && best_cost < std::numeric_limits<double>::infinity() &&
            leaf_cost <= best_cost)
            return make_leaf(node_index, begin, end);

        std::uint32_t left_end = 0, right_begin = 0, right_end = 0;
        int axis = 0;
        bool done = false;
        if (spatial.cost < object.cost) {
            std::uint32_t nl, nr;
            if (partition_spatial(box, spatial, begin, end, end_slot, nl, right_begin, nr)) {
                axis = spatial.axis;
                left_end = begin + nl;
                right_end = right_begin + nr;
                done = true;
            }
        }
        if (!done && object.axis >= 0) {
            axis = object.axis;
            const int split_bin = object.bin;
            const std::uint32_t nl = partition_whole(
                begin, end, end_slot, [&](const Ref& r) { return cb.bin(r.centroid(), axis) < split_bin; },
                right_begin, half_area(object.left), half_area(object.right));
            left_end = begin + nl;
            right_end = right_begin + (count - nl);
            done = true;
        }
        if (!done) {
            // No usable split (identical centroids, or past the depth limit): the median index
            // along the longest centroid axis, which always progresses.
            axis = centroids.largest_axis();
            Ref* refs = refs_.data();
            const std::uint32_t mid = begin + count / 2;
            std::nth_element(refs + begin, refs + mid, refs + end, [&](const Ref& x, const Ref& y) {
                const float cx = x.centroid()[axis], cy = y.centroid()[axis];
                return cx < cy || (cx == cy && x.prim < y.prim);  // a node never holds a primitive twice
            });
            const std::uint32_t nl = mid - begin, nr = end - mid;
            right_begin = begin + left_slots(begin, end_slot, nl, nr);
            std::copy_backward(refs + mid, refs + end, refs + right_begin + nr);
            left_end = mid;
            right_end = right_begin + nr;
        }

        const std::uint32_t left = next_node_.fetch_add(2);
        tree_.nodes[node_index].set_inner(left, axis);
        if (count >= parallel_task_threshold) {
            std::uint32_t used = 0;
            tbb::parallel_invoke([&] { build_node(left, begin, left_end, right_begin, depth + 1); },
                                 [&] { used = build_node(left + 1, right_begin, right_end, end_slot, depth + 1); });
            return used;
        }
        // One after the other: the right child also gets the slots the left one left free, so
        // the budget goes where spatial splits pay (it is still the same at any thread count:
        // tasks only run this sequential code below parallel_task_threshold).
        const std::uint32_t left_used = build_node(left, begin, left_end, right_begin, depth + 1);
        Ref* refs = refs_.data();
        std::copy(refs + right_begin, refs + right_end, refs + left_used);
        return build_node(left + 1, left_used, left_used + (right_end - right_begin), end_slot, depth + 1);
    }

    const BuildInput& in_;
    BuildTree& tree_;
    std::vector<Ref> refs_;  ///< a node owns refs_[begin, end_slot); its references are [begin, end)
    double alpha_area_ = 0.0;
    std::atomic<std::uint32_t> next_node_{0};
};

}  // namespace

BuildTree build_sbvh(const BuildInput& input) {
    BuildTree tree;
    SbvhBuilder(input, tree).build();
    return tree;
}

}  // namespace boxwood::bvh
