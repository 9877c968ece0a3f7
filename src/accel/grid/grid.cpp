#include "boxwood/accel/grid/grid.h"

#include <chrono>
#include <cmath>

#include "space_common.h"

namespace boxwood {

namespace {

/// No grid gets more cells than this, whatever lambda and N (256 MiB of cell offsets).
constexpr std::uint64_t max_total_cells = std::uint64_t(1) << 26;
/// References are 32-bit offsets.
constexpr std::uint64_t max_total_refs = (std::uint64_t(1) << 31);

int clamp_index(double x, int res) {
    // NaN cannot occur: boxes and rays are finite here.
    if (!(x >= 0.0)) return 0;
    if (x >= double(res - 1)) return res - 1;
    return int(x);
}

struct Resolution {
    std::array<int, 3> r{1, 1, 1};
    std::uint64_t cells() const { return std::uint64_t(r[0]) * std::uint64_t(r[1]) * std::uint64_t(r[2]); }
};

Resolution resolution_for(const double extent[3], double k, int max_res) {
    Resolution out;
    for (int a = 0; a < 3; ++a) {
        const double n = std::round(extent[a] * k);
        out.r[a] = int(std::clamp(n, 1.0, double(max_res)));
    }
    return out;
}

/// The density heuristic: cells per axis proportional to the extent, scaled so that the total is
/// about target cells (the largest scale whose total does not exceed it). Solved by bisection on
/// the scale, so flat scenes (one extent near zero: that axis gets one cell) get their cells too.
Resolution density_resolution(const double extent[3], double target, int max_res) {
    const double longest = std::max({extent[0], extent[1], extent[2]});
    double lo = 0.0, hi = double(max_res) / longest * 2.0;
    for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (double(resolution_for(extent, mid, max_res).cells()) <= target) lo = mid;
        else hi = mid;
    }
    return resolution_for(extent, lo, max_res);
}

}  // namespace

Grid::Grid(std::span<const Triangle> input, const BuildOptions& options) : test_(options.triangle_test) {
    options.validate();
    const auto start = std::chrono::steady_clock::now();
    space::KeptTriangles kept = space::keep_non_degenerate(input);
    triangles_ = std::move(kept.triangles);
    prim_ids_ = std::move(kept.prim_ids);
    const std::size_t n = triangles_.size();

    stats_.accel = "grid";
    stats_.triangles = input.size();
    stats_.degenerate = kept.degenerate;
    stats_.reference_cap = std::min<std::uint64_t>(std::uint64_t(options.max_references) * n, max_total_refs);

    if (n > 0) {
        BBox scene;
        for (const Triangle& t : triangles_) scene.extend(t.bounds());
        const double margin = space::cell_margin(scene);
        const std::vector<space::DBox> boxes = space::grown_boxes(triangles_, margin);
        const space::DBox box = space::union_box(boxes, margin);
        double extent[3];
        for (int a = 0; a < 3; ++a) {
            lo_[a] = box.lo[a];
            hi_[a] = box.hi[a];
            extent[a] = hi_[a] - lo_[a];
        }
        const double target =
            std::min(double(options.grid_lambda) * double(n), double(max_total_cells));
        double scaled_target = std::max(1.0, target);
        Resolution res;
        // Lower the resolution until the references fit under the cap (one cell always fits).
        for (;;) {
            res = density_resolution(extent, scaled_target, options.grid_max_resolution);
            std::uint64_t refs = 0;
            for (int a = 0; a < 3; ++a) {
                cell_size_[a] = extent[a] / res.r[a];
                inv_cell_[a] = res.r[a] / extent[a];
            }
            for (const space::DBox& b : boxes) {
                std::uint64_t count = 1;
                for (int a = 0; a < 3; ++a) {
                    const int i0 = clamp_index((b.lo[a] - lo_[a]) * inv_cell_[a], res.r[a]);
                    const int i1 = clamp_index((b.hi[a] - lo_[a]) * inv_cell_[a], res.r[a]);
                    count *= std::uint64_t(i1 - i0 + 1);
                }
                refs += count;
            }
            if (refs <= stats_.reference_cap || res.cells() == 1) break;
            stats_.capped = true;
            scaled_target = std::max(1.0, double(res.cells()) * 0.7);
        }
        res_ = res.r;

        // Counting sort of (cell, triangle) pairs; within a cell, triangles stay in id order.
        const std::size_t cells = res.cells();
        cell_start_.assign(cells + 1, 0);
        std::vector<std::array<int, 6>> ranges(n);
        for (std::size_t t = 0; t < n; ++t) {
            for (int a = 0; a < 3; ++a) {
                ranges[t][a] = clamp_index((boxes[t].lo[a] - lo_[a]) * inv_cell_[a], res_[a]);
                ranges[t][a + 3] = clamp_index((boxes[t].hi[a] - lo_[a]) * inv_cell_[a], res_[a]);
            }
        }
        // The cells of a triangle's box range that the triangle itself comes within the margin of
        // (separating-axis test; a range of one cell needs none). The cap above was checked on
        // the box ranges, an upper bound.
        auto for_cells = [&](std::size_t t, auto&& f) {
            const std::array<int, 6>& rg = ranges[t];
            const bool single = rg[0] == rg[3] && rg[1] == rg[4] && rg[2] == rg[5];
            for (int z = rg[2]; z <= rg[5]; ++z)
                for (int y = rg[1]; y <= rg[4]; ++y)
                    for (int x = rg[0]; x <= rg[3]; ++x) {
                        const int idx[3] = {x, y, z};
                        double clo[3], chi[3];
                        for (int a = 0; a < 3; ++a) {
                            clo[a] = lo_[a] + idx[a] * cell_size_[a];
                            chi[a] = lo_[a] + (idx[a] + 1) * cell_size_[a];
                        }
                        if (single || space::triangle_overlaps_box(triangles_[t], clo, chi, margin))
                            f(std::size_t(x) + std::size_t(res_[0]) * (std::size_t(y) + std::size_t(res_[1]) * std::size_t(z)));
                    }
        };
        for (std::size_t t = 0; t < n; ++t) for_cells(t, [&](std::size_t c) { cell_start_[c + 1]++; });
        for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
        refs_.resize(cell_start_[cells]);
        std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t t = 0; t < n; ++t)
            for_cells(t, [&](std::size_t c) { refs_[fill[c]++] = std::uint32_t(t); });

        // DESIGN.md s.3 with the grid as one root whose children are all the cells.
        const space::DBox cell_box{{0, 0, 0}, {cell_size_[0], cell_size_[1], cell_size_[2]}};
        const double root_area = space::surface_area(box);
        const double cell_area = space::surface_area(cell_box);
        stats_.sah_cost = 1.0 + (root_area > 0 ? cell_area / root_area : 0.0) * double(refs_.size());
        stats_.nodes = 1 + cells;
        stats_.leaves = cells;
        stats_.max_depth = 1;
        occupied_.assign((cells + 63) / 64, 0);
        for (std::size_t c = 0; c < cells; ++c) {
            const bool empty = cell_start_[c] == cell_start_[c + 1];
            stats_.empty_leaves += empty;
            if (!empty) occupied_[c >> 6] |= std::uint64_t(1) << (c & 63);
        }
    }
    stats_.references = refs_.size();
    for (int a = 0; a < 3; ++a) stats_.resolution[a] = res_[a];
    stats_.bytes = cell_start_.size() * sizeof(std::uint32_t) + refs_.size() * sizeof(std::uint32_t) +
                   occupied_.size() * sizeof(std::uint64_t) +
                   triangles_.size() * (sizeof(Triangle) + sizeof(std::uint32_t));
    stats_.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

template <typename Visitor>
void Grid::walk(const Ray& ray, Visitor&& visitor) const {
    if (cell_start_.empty() || !is_valid_ray(ray)) return;
    const space::DRay r(ray);
    double t0 = space::start_limit(ray.tmin), t1 = space::cull_limit(ray.tmax);
    if (!space::slab(r, lo_, hi_, t0, t1)) return;
    int cell[3], step[3];
    double t_next[3];
    for (int a = 0; a < 3; ++a) {
        const double p = r.org[a] + t0 * double(ray.dir[a]);
        cell[a] = clamp_index((p - lo_[a]) * inv_cell_[a], res_[a]);
        if (ray.dir[a] > 0.0f) {
            step[a] = 1;
            t_next[a] = (lo_[a] + (cell[a] + 1) * cell_size_[a] - r.org[a]) * r.inv_dir[a];
        } else if (ray.dir[a] < 0.0f) {
            step[a] = -1;
            t_next[a] = (lo_[a] + cell[a] * cell_size_[a] - r.org[a]) * r.inv_dir[a];
        } else {
            step[a] = 0;
            t_next[a] = INFINITY;
        }
    }
    const std::size_t sx = 1, sy = std::size_t(res_[0]), sz = std::size_t(res_[0]) * std::size_t(res_[1]);
    for (;;) {
        const int axis = t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
        const double t_exit = t_next[axis];
        if (visitor(cell[0] * sx + cell[1] * sy + cell[2] * sz, t_exit)) return;
        if (t_exit > t1) return;  // the ray (or the grid) ends in this cell
        cell[axis] += step[axis];
        if (cell[axis] < 0 || cell[axis] >= res_[axis]) return;
        const int plane = step[axis] > 0 ? cell[axis] + 1 : cell[axis];
        t_next[axis] = (lo_[axis] + plane * cell_size_[axis] - r.org[axis]) * r.inv_dir[axis];
    }
}

template <TriangleTest Test, bool AnyHit, bool Count>
bool Grid::trace(const Ray& ray, Hit& hit, TraversalCounters* counters) const {
    if (cell_start_.empty() || !is_valid_ray(ray)) return false;
    const TriangleTester<Test> tester(ray);
    float best_t = ray.tmax;
    bool found = false;
    const Triangle* tris = triangles_.data();
    const std::uint32_t* ids = prim_ids_.data();
    space::Mailbox mailbox;
    double limit = space::cull_limit(best_t);
    const std::uint64_t* occupied = occupied_.data();
    walk(ray, [&](std::size_t c, double t_exit) {
        if constexpr (Count) counters->nodes_visited++;
        // Most cells are empty: a bit per cell (small enough to stay in cache) skips them
        // without touching the offsets.
        if ((occupied[c >> 6] >> (c & 63)) & 1) {
            const std::uint32_t begin = cell_start_[c], count = cell_start_[c + 1] - begin;
            if (space::test_cell<Test, AnyHit, Count>(refs_.data() + begin, count, tris, ids, ray, tester, best_t,
                                                      hit, mailbox, counters)) {
                found = true;
                return true;
            }
            limit = space::cull_limit(best_t);
        }
        // Every later cell starts at t >= t_exit: stop once nothing there can tie or beat best_t.
        return limit < t_exit;
    });
    return found;
}

Hit Grid::intersect(const Ray& ray) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) trace<TriangleTest::watertight, false, false>(ray, hit, nullptr);
    else trace<TriangleTest::moller_trumbore, false, false>(ray, hit, nullptr);
    return hit;
}

bool Grid::occluded(const Ray& ray) const {
    Hit hit;
    return test_ == TriangleTest::watertight ? trace<TriangleTest::watertight, true, false>(ray, hit, nullptr)
                                             : trace<TriangleTest::moller_trumbore, true, false>(ray, hit, nullptr);
}

Hit Grid::intersect_counted(const Ray& ray, TraversalCounters& counters) const {
    Hit hit;
    if (test_ == TriangleTest::watertight) trace<TriangleTest::watertight, false, true>(ray, hit, &counters);
    else trace<TriangleTest::moller_trumbore, false, true>(ray, hit, &counters);
    return hit;
}

std::vector<std::size_t> Grid::visit_order(const Ray& ray, std::size_t limit) const {
    std::vector<std::size_t> out;
    walk(ray, [&](std::size_t c, double) {
        out.push_back(c);
        return out.size() >= limit;
    });
    return out;
}

}  // namespace boxwood
