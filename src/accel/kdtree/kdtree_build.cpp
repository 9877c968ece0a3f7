// The SAH kD-tree builder of Wald and Havran ("On building fast kd-trees for ray tracing, and on
// doing that in O(N log N)", 2006): per axis one event list sorted once at the root; at each
// node one sweep per axis finds the best plane, the triangles are classified left / right /
// both from the split axis' events, the lists of the one-sided triangles are split in order,
// and only the straddling triangles are clipped to the two child cells ("perfect splits") and
// their new events sorted and merged in. Every step is linear in the node's events, so the
// build is O(n log n).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "boxwood/accel/kdtree/kdtree.h"
#include "boxwood/core/check.h"
#include "boxwood/core/error.h"

namespace boxwood {

namespace {

/// Event types in their sort order at equal positions: ends, then planar, then starts.
enum : std::uint32_t { end_event = 0, planar_event = 1, start_event = 2 };

struct Event {
    float pos;
    std::uint32_t key;  ///< triangle << 2 | type

    std::uint32_t tri() const { return key >> 2; }
    std::uint32_t type() const { return key & 3u; }
    bool operator<(const Event& o) const { return pos < o.pos || (pos == o.pos && type() < o.type()); }
};

using EventLists = std::array<std::vector<Event>, 3>;

enum Side : std::uint8_t { both_sides = 0, left_only = 1, right_only = 2 };

void add_events(EventLists& events, std::uint32_t tri, const BBox& b) {
    for (int a = 0; a < 3; ++a) {
        if (b.lo[a] == b.hi[a]) {
            events[a].push_back({b.lo[a], tri << 2 | planar_event});
        } else {
            events[a].push_back({b.lo[a], tri << 2 | start_event});
            events[a].push_back({b.hi[a], tri << 2 | end_event});
        }
    }
}

/// Surface area of a box given its extents in double (no overflow for huge boxes).
double area(double dx, double dy, double dz) { return 2.0 * (dx * dy + dy * dz + dz * dx); }

double extent(const BBox& b, int a) { return double(b.hi[a]) - double(b.lo[a]); }

/// The largest float <= x (x finite), one ulp lower still for the clip's own rounding.
float floor_float(double x) {
    float f = float(x);
    if (double(f) > x) f = std::nextafter(f, -infinity);
    return std::nextafter(f, -infinity);
}
float ceil_float(double x) {
    float f = float(x);
    if (double(f) < x) f = std::nextafter(f, infinity);
    return std::nextafter(f, infinity);
}

/// Conservative bounds of tri inside `cell`, knowing that `known` (a box from the parent)
/// already contains tri's part in the parent cell: the triangle clipped against the cell's six
/// planes in double (Sutherland-Hodgman), padded by the clip's error bound, rounded outwards to
/// float, and intersected with known & cell. If rounding leaves nothing, known & cell itself.
BBox clipped_bounds(const Triangle& tri, const BBox& known, const BBox& cell) {
    BBox limit{max(known.lo, cell.lo), min(known.hi, cell.hi)};
    double poly[9][3], next[9][3];
    int n = 3;
    const Vec3 v[3] = {tri.p0, tri.p1, tri.p2};
    for (int i = 0; i < 3; ++i)
        for (int a = 0; a < 3; ++a) poly[i][a] = v[i][a];
    for (int a = 0; a < 3 && n > 0; ++a) {
        for (int upper = 0; upper < 2 && n > 0; ++upper) {
            const double plane = upper ? cell.hi[a] : cell.lo[a];
            auto inside = [&](const double* p) { return upper ? p[a] <= plane : p[a] >= plane; };
            int m = 0;
            for (int i = 0; i < n; ++i) {
                const double* cur = poly[i];
                const double* nxt = poly[(i + 1) % n];
                const bool cur_in = inside(cur), nxt_in = inside(nxt);
                if (cur_in) std::copy(cur, cur + 3, next[m++]);
                if (cur_in != nxt_in) {
                    const double s = (plane - cur[a]) / (nxt[a] - cur[a]);
                    for (int b = 0; b < 3; ++b) next[m][b] = cur[b] + s * (nxt[b] - cur[b]);
                    next[m][a] = plane;
                    ++m;
                }
            }
            n = m;
            for (int i = 0; i < n; ++i) std::copy(next[i], next[i] + 3, poly[i]);
        }
    }
    if (n == 0) return limit;
    BBox out;
    for (int a = 0; a < 3; ++a) {
        double lo = poly[0][a], hi = poly[0][a];
        for (int i = 1; i < n; ++i) {
            lo = std::min(lo, poly[i][a]);
            hi = std::max(hi, poly[i][a]);
        }
        // Every clipped coordinate is a few roundings of values no larger than `scale`.
        double scale = std::max({std::fabs(double(v[0][a])), std::fabs(double(v[1][a])),
                                 std::fabs(double(v[2][a])), std::fabs(double(cell.lo[a])),
                                 std::fabs(double(cell.hi[a]))});
        const double pad = scale * 0x1p-40;
        out.lo[a] = std::max(floor_float(lo - pad), limit.lo[a]);
        out.hi[a] = std::min(ceil_float(hi + pad), limit.hi[a]);
        if (out.lo[a] > out.hi[a]) return limit;
    }
    return out;
}

struct Split {
    int axis = -1;
    float pos = 0.0f;
    bool planar_left = true;
    double cost = std::numeric_limits<double>::infinity();
};

class KdBuilder {
public:
    KdBuilder(const std::vector<Triangle>& tris, const BuildOptions& options, std::vector<KdNode>& nodes,
              std::vector<std::uint32_t>& refs, AccelStats& stats)
        : tris_(tris), nodes_(nodes), refs_(refs), stats_(stats) {
        const std::size_t n = tris.size();
        traversal_cost_ = options.sah_traversal_cost;
        intersection_cost_ = options.sah_intersection_cost;
        empty_factor_ = 1.0 - double(options.kd_empty_bonus);
        depth_cap_ = options.kd_max_depth > 0
                         ? options.kd_max_depth
                         : int(std::lround(8.0 + 1.3 * std::log2(double(std::max<std::size_t>(n, 1)))));
        depth_cap_ = std::clamp(depth_cap_, 1, 64);
        reference_cap_ = std::max<double>(double(n), double(options.kd_max_references) * double(n));
        side_.assign(n, both_sides);
        known_.resize(n);
    }

    void run(const BBox& root) {
        root_area_ = area(extent(root, 0), extent(root, 1), extent(root, 2));
        stats_.depth_limit = std::uint64_t(depth_cap_);
        std::vector<std::uint32_t> all(tris_.size());
        EventLists events;
        for (auto& e : events) e.reserve(2 * tris_.size());
        for (std::uint32_t t = 0; t < tris_.size(); ++t) {
            all[t] = t;
            add_events(events, t, tris_[t].bounds());
        }
        for (auto& e : events) std::sort(e.begin(), e.end());
        references_ = double(tris_.size());
        build(root, std::move(all), std::move(events), 0);
    }

private:
    Split find_split(const BBox& cell, std::size_t n, const EventLists& events) const {
        Split best;
        const double d[3] = {extent(cell, 0), extent(cell, 1), extent(cell, 2)};
        const double cell_area = area(d[0], d[1], d[2]);
        if (!(cell_area > 0.0)) return best;
        const double inv_area = 1.0 / cell_area;
        auto cost = [&](double pl, double pr, std::size_t nl, std::size_t nr) {
            const double c = traversal_cost_ + intersection_cost_ * (pl * double(nl) + pr * double(nr));
            return (nl == 0 || nr == 0) ? c * empty_factor_ : c;
        };
        for (int k = 0; k < 3; ++k) {
            if (!(cell.hi[k] > cell.lo[k])) continue;
            const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
            const std::vector<Event>& list = events[k];
            std::size_t nl = 0, nr = n;
            for (std::size_t i = 0; i < list.size();) {
                const float p = list[i].pos;
                std::size_t ends = 0, planars = 0, starts = 0;
                while (i < list.size() && list[i].pos == p && list[i].type() == end_event) ++ends, ++i;
                while (i < list.size() && list[i].pos == p && list[i].type() == planar_event) ++planars, ++i;
                while (i < list.size() && list[i].pos == p && list[i].type() == start_event) ++starts, ++i;
                nr -= planars + ends;
                if (p > cell.lo[k] && p < cell.hi[k]) {
                    const double dl = double(p) - double(cell.lo[k]), dr = double(cell.hi[k]) - double(p);
                    const double pl = area(dl, d[k1], d[k2]) * inv_area;
                    const double pr = area(dr, d[k1], d[k2]) * inv_area;
                    const double c_left = cost(pl, pr, nl + planars, nr);
                    const double c_right = cost(pl, pr, nl, nr + planars);
                    if (c_left < best.cost) best = {k, p, true, c_left};
                    if (c_right < best.cost) best = {k, p, false, c_right};
                }
                nl += starts + planars;
            }
        }
        return best;
    }

    void make_leaf(const BBox& cell, const std::vector<std::uint32_t>& tris, int depth, std::uint32_t index) {
        BOXWOOD_CHECK(refs_.size() < (std::size_t(1) << 32) && tris.size() < (std::size_t(1) << 30));
        nodes_[index] = KdNode{3u | std::uint32_t(tris.size()) << 2, std::uint32_t(refs_.size())};
        refs_.insert(refs_.end(), tris.begin(), tris.end());
        stats_.leaves++;
        stats_.max_depth = std::max<std::uint64_t>(stats_.max_depth, std::uint64_t(depth));
        stats_.sah_cost += cell_weight(cell) * double(tris.size());
    }

    double cell_weight(const BBox& cell) const {
        return root_area_ > 0.0 ? area(extent(cell, 0), extent(cell, 1), extent(cell, 2)) / root_area_ : 0.0;
    }

    void build(const BBox& cell, std::vector<std::uint32_t> tris, EventLists events, int depth) {
        const std::uint32_t index = std::uint32_t(nodes_.size());
        BOXWOOD_CHECK(nodes_.size() < (std::size_t(1) << 30));
        nodes_.push_back({});
        const std::size_t n = tris.size();
        if (n == 0) return make_leaf(cell, tris, depth, index);
        const Split split = find_split(cell, n, events);
        if (split.axis < 0 || !(split.cost < intersection_cost_ * double(n))) return make_leaf(cell, tris, depth, index);
        if (depth >= depth_cap_) {
            stats_.depth_limit_leaves++;
            return make_leaf(cell, tris, depth, index);
        }
        const int k = split.axis;
        const float p = split.pos;

        // Classify from the split axis' events.
        for (std::uint32_t t : tris) side_[t] = both_sides;
        for (const Event& e : events[k]) {
            const std::uint32_t t = e.tri();
            switch (e.type()) {
                case end_event:
                    if (e.pos <= p) side_[t] = left_only;
                    break;
                case start_event:
                    if (e.pos >= p) side_[t] = right_only;
                    break;
                default:
                    side_[t] = (e.pos < p || (e.pos == p && split.planar_left)) ? left_only : right_only;
                    break;
            }
        }
        std::vector<std::uint32_t> left, right, straddling;
        for (std::uint32_t t : tris) {
            if (side_[t] == left_only) left.push_back(t);
            else if (side_[t] == right_only) right.push_back(t);
            else straddling.push_back(t);
        }
        if (references_ + double(straddling.size()) > reference_cap_) {
            stats_.reference_limit_leaves++;
            return make_leaf(cell, tris, depth, index);
        }
        references_ += double(straddling.size());
        std::vector<std::uint32_t>().swap(tris);

        // The straddlers' current bounds, read back from their events.
        for (int a = 0; a < 3; ++a)
            for (const Event& e : events[a]) {
                const std::uint32_t t = e.tri();
                if (side_[t] != both_sides) continue;
                if (e.type() != end_event) known_[t].lo[a] = e.pos;
                if (e.type() != start_event) known_[t].hi[a] = e.pos;
            }
        BBox cell_left = cell, cell_right = cell;
        cell_left.hi[k] = p;
        cell_right.lo[k] = p;
        EventLists new_left, new_right;
        for (std::uint32_t t : straddling) {
            add_events(new_left, t, clipped_bounds(tris_[t], known_[t], cell_left));
            add_events(new_right, t, clipped_bounds(tris_[t], known_[t], cell_right));
        }
        EventLists events_left, events_right;
        for (int a = 0; a < 3; ++a) {
            std::vector<Event> only_left, only_right;
            only_left.reserve(events[a].size());
            only_right.reserve(events[a].size());
            for (const Event& e : events[a]) {
                const Side s = Side(side_[e.tri()]);
                if (s == left_only) only_left.push_back(e);
                else if (s == right_only) only_right.push_back(e);
            }
            std::vector<Event>().swap(events[a]);
            std::sort(new_left[a].begin(), new_left[a].end());
            std::sort(new_right[a].begin(), new_right[a].end());
            events_left[a].resize(only_left.size() + new_left[a].size());
            std::merge(only_left.begin(), only_left.end(), new_left[a].begin(), new_left[a].end(),
                       events_left[a].begin());
            events_right[a].resize(only_right.size() + new_right[a].size());
            std::merge(only_right.begin(), only_right.end(), new_right[a].begin(), new_right[a].end(),
                       events_right[a].begin());
        }
        left.insert(left.end(), straddling.begin(), straddling.end());
        right.insert(right.end(), straddling.begin(), straddling.end());
        std::vector<std::uint32_t>().swap(straddling);

        stats_.sah_cost += cell_weight(cell);
        build(cell_left, std::move(left), std::move(events_left), depth + 1);
        const std::uint32_t right_index = std::uint32_t(nodes_.size());
        build(cell_right, std::move(right), std::move(events_right), depth + 1);
        nodes_[index] = KdNode{std::uint32_t(k) | right_index << 2, std::bit_cast<std::uint32_t>(p)};
    }

    const std::vector<Triangle>& tris_;
    std::vector<KdNode>& nodes_;
    std::vector<std::uint32_t>& refs_;
    AccelStats& stats_;
    std::vector<std::uint8_t> side_;
    std::vector<BBox> known_;
    double traversal_cost_ = 1.0, intersection_cost_ = 1.0, empty_factor_ = 0.8;
    int depth_cap_ = 64;
    double reference_cap_ = 0.0, references_ = 0.0, root_area_ = 0.0;
};

}  // namespace

KdTree::KdTree(std::span<const Triangle> triangles, const BuildOptions& options) : test_(options.triangle_test) {
    const auto start = std::chrono::steady_clock::now();
    if (triangles.size() >= (std::size_t(1) << 30))
        throw InvalidArgument("kdtree: at most 2^30 - 1 triangles (got " + std::to_string(triangles.size()) + ")");
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        if (is_degenerate(triangles[i])) continue;
        triangles_.push_back(triangles[i]);
        prim_ids_.push_back(std::uint32_t(i));
        bounds_.extend(triangles[i].bounds());
    }
    stats_.accel = "kdtree";
    stats_.triangles = triangles.size();
    stats_.degenerate = triangles.size() - triangles_.size();
    if (!triangles_.empty()) {
        KdBuilder builder(triangles_, options, nodes_, references_, stats_);
        builder.run(bounds_);
        // Renumber the triangles in the order the leaves first reference them, so a leaf's
        // triangles mostly sit next to each other in memory (bunny, random rays: the triangle
        // loads were a third of the traversal time before).
        constexpr std::uint32_t unset = 0xFFFFFFFFu;
        std::vector<std::uint32_t> new_index(triangles_.size(), unset);
        std::vector<Triangle> tris;
        std::vector<std::uint32_t> ids;
        tris.reserve(triangles_.size());
        ids.reserve(triangles_.size());
        for (std::uint32_t& ref : references_) {
            if (new_index[ref] == unset) {
                new_index[ref] = std::uint32_t(tris.size());
                tris.push_back(triangles_[ref]);
                ids.push_back(prim_ids_[ref]);
            }
            ref = new_index[ref];
        }
        BOXWOOD_CHECK(tris.size() == triangles_.size());
        triangles_ = std::move(tris);
        prim_ids_ = std::move(ids);
    }
    nodes_.shrink_to_fit();
    references_.shrink_to_fit();
    stats_.nodes = nodes_.size();
    stats_.references = references_.size();
    stats_.bytes = nodes_.size() * sizeof(KdNode) + references_.size() * sizeof(std::uint32_t) +
                   triangles_.size() * (sizeof(Triangle) + sizeof(std::uint32_t));
    stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace boxwood
