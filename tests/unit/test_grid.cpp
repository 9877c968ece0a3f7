// The uniform grid's own structure: resolution from the density heuristic, the reference cap on
// adversarial input, the 3D-DDA's cell order, axis-parallel rays on cell planes, and stats
// against a recount. (Exact agreement with brute force on every shared case is in
// tests/property/test_accel_vs_brute.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/grid/grid.h"
#include "synthetic.h"

namespace boxwood {
namespace {

/// True when some point of the triangle (a 17 x 17 barycentric lattice: vertices, edge points and
/// inside points) lies in the closed box lo..hi: the triangle touches the box, so any conservative
/// assignment must list it there.
bool samples_touch(const Triangle& tri, const double lo[3], const double hi[3]) {
    constexpr int n = 16;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
            const double u = double(i) / n, v = double(j) / n;
            bool inside = true;
            for (int a = 0; a < 3; ++a) {
                const double p = (1 - u - v) * tri.p0[a] + u * tri.p1[a] + v * tri.p2[a];
                inside = inside && p >= lo[a] && p <= hi[a];
            }
            if (inside) return true;
        }
    return false;
}


BuildOptions grid_options(float lambda = 4.0f) {
    BuildOptions o;
    o.accel = "grid";
    o.grid_lambda = lambda;
    return o;
}

void expect_same_as_brute(const Accel& accel, const std::vector<Triangle>& tris, const std::vector<Ray>& rays,
                          std::size_t min_hits) {
    const BruteForce brute(tris, TriangleTest::watertight);
    std::size_t hits = 0, bad = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const Hit want = brute.intersect(rays[i]), got = accel.intersect(rays[i]);
        hits += want.is_hit();
        const bool same = got.prim == want.prim && (!want.is_hit() || (got.t == want.t && got.u == want.u && got.v == want.v));
        const bool occ_same = accel.occluded(rays[i]) == brute.occluded(rays[i]);
        if ((!same || !occ_same) && ++bad <= 5)
            ADD_FAILURE() << "ray " << i << ": want prim " << want.prim << " t " << want.t << ", got prim " << got.prim
                          << " t " << got.t;
    }
    EXPECT_EQ(bad, 0u);
    EXPECT_GE(hits, min_hits);
}

TEST(Grid, ResolutionFollowsTheDensityHeuristic) {
    // A soup filling a box of extents about 4 x 2 x 1: cells per axis in that ratio, about
    // lambda x N cells in all (the largest such grid not above lambda x N).
    std::vector<Triangle> tris = test::random_soup(2000, 3);
    for (Triangle& t : tris)
        for (Vec3* p : {&t.p0, &t.p1, &t.p2}) *p = Vec3{p->x * 4.0f, p->y * 2.0f, p->z};
    for (float lambda : {1.0f, 4.0f, 16.0f}) {
        const Grid grid(tris, grid_options(lambda));
        const auto r = grid.resolution();
        const double cells = double(r[0]) * r[1] * r[2];
        const double target = lambda * double(tris.size());
        EXPECT_LE(cells, target) << lambda;
        EXPECT_GE(cells, 0.5 * target) << lambda;
        EXPECT_NEAR(double(r[0]) / r[2], 4.0, 0.8) << lambda;
        EXPECT_NEAR(double(r[1]) / r[2], 2.0, 0.5) << lambda;
        EXPECT_EQ(grid.cell_count(), std::size_t(cells));
        const AccelStats s = grid.stats();
        EXPECT_EQ(s.resolution[0], r[0]);
        EXPECT_EQ(s.resolution[1], r[1]);
        EXPECT_EQ(s.resolution[2], r[2]);
    }
    // Resolution grows with lambda.
    const auto a = Grid(tris, grid_options(1.0f)).resolution(), b = Grid(tris, grid_options(16.0f)).resolution();
    EXPECT_GT(b[0], a[0]);
    // The per-axis cap holds.
    BuildOptions capped = grid_options(1000.0f);
    capped.grid_max_resolution = 10;
    const auto c = Grid(tris, capped).resolution();
    EXPECT_LE(std::max({c[0], c[1], c[2]}), 10);
}

TEST(Grid, FlatSceneGetsOneCellAcrossItsThinAxis) {
    std::vector<Triangle> flat;
    for (int i = 0; i < 400; ++i) {
        const float x = float(i % 20), y = float(i / 20);
        flat.push_back({{x, y, 0}, {x + 1, y, 0}, {x, y + 1, 0}});
    }
    const Grid grid(flat, grid_options());
    const auto r = grid.resolution();
    EXPECT_EQ(r[2], 1);
    EXPECT_GT(r[0], 10);
    EXPECT_LE(double(r[0]) * r[1], 4.0 * 400);
    std::vector<Ray> rays;
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(0.0f, 20.0f), w(-1.0f, 1.0f);
    for (int i = 0; i < 500; ++i) rays.push_back({{u(rng), u(rng), i % 2 ? 1.0f : -1.0f}, 0.0f, {w(rng), w(rng), i % 2 ? -1.0f : 1.0f}, infinity});
    expect_same_as_brute(grid, flat, rays, 200);
}

TEST(Grid, ReferencesStayUnderTheCapOnHugeOverlappingTriangles) {
    // 3000 triangles that each cover the whole scene (every cell) among small ones: without the
    // cap a lambda x N grid would hold ~3000 x 4N references.
    std::vector<Triangle> tris = test::random_soup(1000, 5);
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> u(-0.1f, 0.1f);
    for (int i = 0; i < 3000; ++i)
        tris.push_back({{u(rng), u(rng), u(rng)}, {1 + u(rng), 1 + u(rng), u(rng)}, {u(rng), 1 + u(rng), 1 + u(rng)}});
    for (int cap : {1, 4, 32}) {
        BuildOptions o = grid_options();
        o.max_references = cap;
        const Grid grid(tris, o);
        const AccelStats s = grid.stats();
        EXPECT_LE(s.references, std::uint64_t(cap) * tris.size()) << cap;
        EXPECT_EQ(s.reference_cap, std::uint64_t(cap) * tris.size());
        EXPECT_TRUE(s.capped) << cap;
        EXPECT_GE(s.references, tris.size());  // every triangle is somewhere
        if (cap == 4) expect_same_as_brute(grid, tris, test::random_rays(test::bounds_of(tris), 300, 7), 100);
    }
    // A benign scene is not capped.
    const std::vector<Triangle> soup = test::random_soup(2000, 8);
    EXPECT_FALSE(Grid(soup, grid_options()).stats().capped);
}

/// The box of cell c (index x + rx * (y + ry * z)).
void cell_box(const Grid& g, std::size_t c, double lo[3], double hi[3]) {
    const auto r = g.resolution();
    const std::size_t idx[3] = {c % std::size_t(r[0]), (c / std::size_t(r[0])) % std::size_t(r[1]),
                                c / (std::size_t(r[0]) * std::size_t(r[1]))};
    for (int a = 0; a < 3; ++a) {
        lo[a] = g.lo()[a] + double(idx[a]) * g.cell_size()[a];
        hi[a] = lo[a] + g.cell_size()[a];
    }
}

/// Entry and exit of a ray into a box, in double (no tolerance).
bool ray_box(const Ray& ray, const double lo[3], const double hi[3], double& t0, double& t1) {
    t0 = -INFINITY, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        if (ray.dir[a] == 0.0f) {
            if (ray.org[a] < lo[a] || ray.org[a] > hi[a]) return false;
            continue;
        }
        double ta = (lo[a] - ray.org[a]) / ray.dir[a], tb = (hi[a] - ray.org[a]) / ray.dir[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    return t0 <= t1;
}

TEST(Grid, DdaVisitsTheCellsAlongTheRayInOrder) {
    const std::vector<Triangle> tris = test::random_soup(3000, 9);
    const Grid grid(tris, grid_options());
    const auto r = grid.resolution();
    std::vector<Ray> rays = test::random_rays(test::bounds_of(tris), 300, 10);
    // Rays from outside the grid and from inside it.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int i = 0; i < 200; ++i) rays.push_back({{0.5f + 3 * u(rng), 0.5f + 3 * u(rng), 0.5f + 3 * u(rng)}, 0.0f,
                                                  {u(rng), u(rng), u(rng)}, infinity});
    std::size_t long_walks = 0;
    for (const Ray& ray : rays) {
        const std::vector<std::size_t> cells = grid.visit_order(ray, 1u << 20);
        double prev_t0 = -INFINITY;
        for (std::size_t i = 0; i < cells.size(); ++i) {
            double lo[3], hi[3], t0, t1;
            cell_box(grid, cells[i], lo, hi);
            // Each visited cell is pierced by the ray (up to rounding), at a later entry than
            // the previous one.
            const double eps = 1e-9;
            double glo[3], ghi[3];
            for (int a = 0; a < 3; ++a) glo[a] = lo[a] - eps, ghi[a] = hi[a] + eps;
            ASSERT_TRUE(ray_box(ray, glo, ghi, t0, t1)) << "cell " << cells[i];
            EXPECT_GE(t0, prev_t0 - 1e-9);
            prev_t0 = t0;
            if (i > 0) {  // face neighbours: one index differs, by one
                const long d = long(cells[i]) - long(cells[i - 1]);
                const long rx = r[0], rxy = long(r[0]) * r[1];
                EXPECT_TRUE(d == 1 || d == -1 || d == rx || d == -rx || d == rxy || d == -rxy) << d;
            }
        }
        // Every cell the ray passes through the middle of (sampled) is visited.
        const std::set<std::size_t> visited(cells.begin(), cells.end());
        double t0, t1;
        if (ray_box(ray, grid.lo(), std::array<double, 3>{grid.lo()[0] + r[0] * grid.cell_size()[0],
                                                           grid.lo()[1] + r[1] * grid.cell_size()[1],
                                                           grid.lo()[2] + r[2] * grid.cell_size()[2]}.data(),
                    t0, t1)) {
            t0 = std::max(t0, double(ray.tmin));
            t1 = std::min(t1, double(ray.tmax));
            for (int s = 1; s < 64 && t0 < t1; ++s) {
                const double t = t0 + (t1 - t0) * s / 64.0;
                std::size_t idx[3];
                for (int a = 0; a < 3; ++a)
                    idx[a] = std::size_t(std::clamp(int((ray.org[a] + t * ray.dir[a] - grid.lo()[a]) / grid.cell_size()[a]), 0, r[a] - 1));
                const std::size_t c = idx[0] + std::size_t(r[0]) * (idx[1] + std::size_t(r[1]) * idx[2]);
                EXPECT_TRUE(visited.count(c)) << "cell " << c << " at t " << t << " not visited";
            }
            long_walks += cells.size() > 5;
        }
    }
    EXPECT_GT(long_walks, 100u);
}

TEST(Grid, AxisParallelRaysOnCellPlanesAndSignedZeros) {
    // Axis-aligned quads; rays parallel to an axis whose other coordinates lie exactly on cell
    // planes (where the DDA's next-plane distances are 0 * inf), with +0 and -0 components.
    const std::vector<Triangle> tris = test::axis_aligned_quads(6);
    const Grid grid(tris, grid_options());
    const auto r = grid.resolution();
    std::vector<Ray> rays;
    std::mt19937 rng(12);
    for (int i = 0; i < 1500; ++i) {
        const int axis = i % 3, a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        Ray ray;
        Vec3 o{}, d{};
        o[axis] = (i / 3) % 2 ? -1.0f : 2.0f;
        d[axis] = (i / 3) % 2 ? 1.0f : -1.0f;
        d[a1] = (i & 8) ? -0.0f : 0.0f;
        d[a2] = (i & 16) ? -0.0f : 0.0f;
        o[a1] = float(grid.lo()[a1] + double(rng() % (r[a1] + 1)) * grid.cell_size()[a1]);
        o[a2] = float(grid.lo()[a2] + double(rng() % (r[a2] + 1)) * grid.cell_size()[a2]);
        ray.org = o;
        ray.dir = d;
        rays.push_back(ray);
    }
    expect_same_as_brute(grid, tris, rays, 100);
}

TEST(Grid, StatsEqualARecount) {
    const std::vector<Triangle> tris = test::random_soup(2500, 13);
    std::vector<Triangle> with_degenerate = tris;
    with_degenerate.push_back({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}});
    const Grid grid(with_degenerate, grid_options());
    const AccelStats s = grid.stats();
    EXPECT_EQ(s.accel, "grid");
    EXPECT_EQ(s.builder, "");
    EXPECT_EQ(s.triangles, tris.size() + 1);
    EXPECT_EQ(s.degenerate, 1u);
    std::uint64_t refs = 0, empty = 0;
    for (std::size_t c = 0; c < grid.cell_count(); ++c) {
        refs += grid.cell(c).size();
        empty += grid.cell(c).empty();
        // Each cell lists triangles in increasing id order, each once.
        EXPECT_TRUE(std::is_sorted(grid.cell(c).begin(), grid.cell(c).end()));
    }
    EXPECT_EQ(s.references, refs);
    EXPECT_EQ(s.empty_leaves, empty);
    EXPECT_EQ(s.nodes, grid.cell_count() + 1);
    EXPECT_EQ(s.leaves, grid.cell_count());
    EXPECT_EQ(s.max_depth, 1u);
    EXPECT_EQ(s.bytes, (grid.cell_count() + 1) * 4 + refs * 4 + (grid.cell_count() + 63) / 64 * 8 +
                           grid.triangles().size() * (sizeof(Triangle) + 4));
    // SAH: the root plus every cell weighted by its area (all cells alike) and triangle count.
    const double* cs = grid.cell_size();
    const auto r = grid.resolution();
    const double ex = cs[0] * r[0], ey = cs[1] * r[1], ez = cs[2] * r[2];
    const double ratio = (cs[0] * cs[1] + cs[1] * cs[2] + cs[2] * cs[0]) / (ex * ey + ey * ez + ez * ex);
    EXPECT_NEAR(s.sah_cost, 1.0 + ratio * double(refs), 1e-6 * s.sah_cost);
    // Conservative assignment: a triangle is in every cell it touches; and the separating-axis
    // test keeps it out of most cells its bounding box merely overlaps.
    std::uint64_t box_overlaps = 0;
    for (std::size_t t = 0; t < grid.triangles().size(); t += 7) {
        const BBox b = grid.triangles()[t].bounds();
        for (std::size_t c = 0; c < grid.cell_count(); ++c) {
            double lo[3], hi[3];
            cell_box(grid, c, lo, hi);
            bool overlaps = true;
            for (int a = 0; a < 3; ++a) overlaps = overlaps && b.lo[a] <= hi[a] && b.hi[a] >= lo[a];
            box_overlaps += overlaps;
            if (!samples_touch(grid.triangles()[t], lo, hi)) continue;
            const auto cell = grid.cell(c);
            EXPECT_TRUE(std::binary_search(cell.begin(), cell.end(), std::uint32_t(t))) << "triangle " << t << " cell " << c;
        }
    }
    std::uint64_t listed = 0;
    for (std::size_t t = 0; t < grid.triangles().size(); t += 7)
        for (std::size_t c = 0; c < grid.cell_count(); ++c)
            listed += std::binary_search(grid.cell(c).begin(), grid.cell(c).end(), std::uint32_t(t));
    EXPECT_LT(listed, box_overlaps);
}

TEST(Grid, EmptyAndAllDegenerateScenesMiss) {
    const std::vector<Triangle> none;
    const Grid empty(none, grid_options());
    EXPECT_FALSE(empty.intersect({{0, 0, 0}, 0, {1, 0, 0}, infinity}).is_hit());
    EXPECT_EQ(empty.stats().nodes, 0u);
    const std::vector<Triangle> degenerate{{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}};
    const Grid d(degenerate, grid_options());
    EXPECT_EQ(d.stats().degenerate, 1u);
    EXPECT_FALSE(d.occluded({{-1, 0, 0}, 0, {1, 1, 1}, infinity}));
}

TEST(Grid, BadOptionsAreRejected) {
    for (auto set : {+[](BuildOptions& o) { o.grid_lambda = 0.0f; }, +[](BuildOptions& o) { o.grid_lambda = NAN; },
                     +[](BuildOptions& o) { o.grid_max_resolution = 0; },
                     +[](BuildOptions& o) { o.max_references = 0; }}) {
        BuildOptions o = grid_options();
        set(o);
        EXPECT_THROW(o.validate(), std::exception);
    }
    // The BVH builder name does not matter to the grid.
    BuildOptions o = grid_options();
    o.builder = "whatever";
    EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace boxwood
