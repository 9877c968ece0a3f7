// The adaptive octree's own structure: leaf limit and depth cap, the reference cap on
// adversarial input, adaptivity on a teapot in a stadium, front-to-back traversal, rays lying in
// mid-planes, and stats against a recount. (Exact agreement with brute force on every shared
// case is in tests/property/test_accel_vs_brute.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/grid/grid.h"
#include "boxwood/accel/octree/octree.h"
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


BuildOptions octree_options(int leaf_size = 8, int max_depth = 24) {
    BuildOptions o;
    o.accel = "octree";
    o.octree_leaf_size = leaf_size;
    o.octree_max_depth = max_depth;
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

/// Walks the tree with each node's box and depth.
void walk(const Octree& o, const std::function<void(const OctreeNode&, const double*, const double*, int)>& f) {
    if (o.nodes().empty()) return;
    std::function<void(std::uint32_t, const double*, const double*, int)> rec = [&](std::uint32_t i, const double* lo,
                                                                                     const double* hi, int depth) {
        const OctreeNode& n = o.nodes()[i];
        f(n, lo, hi, depth);
        if (n.is_leaf()) return;
        for (int c = 0; c < 8; ++c) {
            double clo[3], chi[3];
            for (int a = 0; a < 3; ++a) {
                const double mid = 0.5 * (lo[a] + hi[a]);
                clo[a] = (c >> a) & 1 ? mid : lo[a];
                chi[a] = (c >> a) & 1 ? hi[a] : mid;
            }
            rec(n.index + std::uint32_t(c), clo, chi, depth + 1);
        }
    };
    rec(0, o.root_lo(), o.root_hi(), 0);
}

double area(const double* lo, const double* hi) {
    const double x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
    return 2 * (x * y + y * z + z * x);
}

TEST(Octree, StatsEqualARecountAndAssignmentIsConservative) {
    std::vector<Triangle> tris = test::random_soup(3000, 41);
    tris.push_back({{0, 0, 0}, {0, 0, 0}, {1, 1, 1}});  // degenerate
    const Octree o(tris, octree_options());
    const AccelStats s = o.stats();
    EXPECT_EQ(s.accel, "octree");
    EXPECT_EQ(s.builder, "");
    EXPECT_EQ(s.degenerate, 1u);
    std::uint64_t nodes = 0, leaves = 0, refs = 0, empty = 0, depth = 0;
    double sah = 0.0;
    const double root_area = area(o.root_lo(), o.root_hi());
    walk(o, [&](const OctreeNode& n, const double* lo, const double* hi, int d) {
        ++nodes;
        depth = std::max<std::uint64_t>(depth, std::uint64_t(d));
        if (!n.is_leaf()) {
            sah += area(lo, hi) / root_area;
            return;
        }
        ++leaves;
        refs += n.count;
        empty += n.count == 0;
        sah += area(lo, hi) / root_area * n.count;
        // Conservative: every triangle that touches the leaf is listed in it.
        const auto begin = o.refs().begin() + n.index, end = begin + n.count;
        EXPECT_TRUE(std::is_sorted(begin, end));
        for (std::size_t t = 0; t < o.triangles().size(); t += 11) {
            if (samples_touch(o.triangles()[t], lo, hi)) {
                EXPECT_TRUE(std::binary_search(begin, end, std::uint32_t(t))) << "triangle " << t;
            }
        }
    });
    EXPECT_EQ(s.nodes, nodes);
    EXPECT_EQ(nodes, o.nodes().size());  // no unreachable nodes
    EXPECT_EQ(s.leaves, leaves);
    EXPECT_EQ(s.references, refs);
    EXPECT_EQ(refs, o.refs().size());
    EXPECT_EQ(s.empty_leaves, empty);
    EXPECT_EQ(s.max_depth, depth);
    EXPECT_NEAR(s.sah_cost, sah, 1e-9 * sah);
    EXPECT_EQ(s.bytes, nodes * sizeof(OctreeNode) + refs * 4 + o.triangles().size() * (sizeof(Triangle) + 4));
    EXPECT_GT(depth, 2u);
}

TEST(Octree, LeafLimitAndDepthCap) {
    const std::vector<Triangle> tris = test::random_soup(4000, 42);
    for (int max_depth : {0, 1, 3, 6}) {
        const Octree o(tris, octree_options(1, max_depth));
        EXPECT_LE(o.stats().max_depth, std::uint64_t(max_depth));
        if (max_depth == 0) {
            EXPECT_EQ(o.stats().nodes, 1u);
        }
        EXPECT_TRUE(o.stats().capped);  // leaf size 1 is out of reach at these depths
        expect_same_as_brute(o, tris, test::random_rays(test::bounds_of(tris), 200, 43), 50);
    }
    // With depth to spare and small separated triangles, every leaf is within the limit.
    std::vector<Triangle> small_tris = test::random_soup(4000, 49);
    for (Triangle& t : small_tris) {
        const Vec3 c = t.centroid();
        for (Vec3* p : {&t.p0, &t.p1, &t.p2}) *p = c + (*p - c) * 0.05f;
    }
    const Octree o(small_tris, octree_options(8, 24));
    EXPECT_FALSE(o.stats().capped);
    walk(o, [&](const OctreeNode& n, const double*, const double*, int) {
        if (n.is_leaf()) {
            EXPECT_LE(n.count, 8u);
        }
    });
    expect_same_as_brute(o, small_tris, test::random_rays(test::bounds_of(small_tris), 300, 50), 1);
}

TEST(Octree, ReferencesStayUnderTheCapOnHugeOverlappingTriangles) {
    std::vector<Triangle> tris = test::random_soup(1000, 44);
    std::mt19937 rng(45);
    std::uniform_real_distribution<float> u(-0.1f, 0.1f);
    for (int i = 0; i < 2000; ++i)
        tris.push_back({{u(rng), u(rng), u(rng)}, {1 + u(rng), 1 + u(rng), u(rng)}, {u(rng), 1 + u(rng), 1 + u(rng)}});
    for (int cap : {1, 2, 8}) {
        BuildOptions opt = octree_options(4, 16);
        opt.max_references = cap;
        const Octree o(tris, opt);
        EXPECT_LE(o.stats().references, std::uint64_t(cap) * tris.size()) << cap;
        EXPECT_LE(o.stats().nodes, 8u * o.stats().references + 1) << cap;
        if (cap == 2) expect_same_as_brute(o, tris, test::random_rays(test::bounds_of(tris), 300, 46), 100);
    }
}

TEST(Octree, AdaptsToATeapotInAStadium) {
    // A dense sphere 0.02 across inside a closed box 2000 across: the octree goes deep where the
    // sphere is and keeps leaves small; the uniform grid (same cell budget) cannot.
    std::vector<Triangle> tris = test::closed_sphere({0.3f, 0.2f, 0.1f}, 0.01f, 4);
    const std::size_t sphere = tris.size();
    for (Triangle t : test::closed_cube(2, 2000.0f)) {
        for (Vec3* v : {&t.p0, &t.p1, &t.p2}) *v = *v - Vec3{1000.0f, 1000.0f, 1000.0f};
        tris.push_back(t);
    }
    const Octree o(tris, octree_options());
    EXPECT_GE(o.stats().max_depth, 12u);
    EXPECT_LT(o.stats().references, 16 * tris.size());
    std::uint32_t largest = 0;
    walk(o, [&](const OctreeNode& n, const double*, const double*, int) {
        if (n.is_leaf()) largest = std::max(largest, n.count);
    });
    EXPECT_LT(largest, sphere / 10);
    BuildOptions g;
    g.accel = "grid";
    const Grid grid(tris, g);
    std::size_t grid_largest = 0;
    for (std::size_t c = 0; c < grid.cell_count(); ++c) grid_largest = std::max(grid_largest, grid.cell(c).size());
    EXPECT_EQ(grid_largest, sphere);  // the whole sphere in one cell
    // Rays at the sphere test few triangles in the octree.
    const std::vector<Ray> rays = test::rays_from_point({0.33f, 0.2f, 0.1f}, 300, 47);
    TraversalCounters counters;
    for (const Ray& r : rays) o.intersect_counted(r, counters);
    EXPECT_LT(double(counters.triangles_tested) / rays.size(), double(sphere) / 20);
    expect_same_as_brute(o, tris, rays, 280);
}

TEST(Octree, FrontToBackStopsEarly) {
    // A row of 64 parallel squares along x; a ray along +x (or -x) hits the first one it meets and
    // must not visit many leaves beyond it.
    std::vector<Triangle> tris;
    for (int i = 0; i < 64; ++i) {
        const float x = float(i);
        tris.push_back({{x, 0, 0}, {x, 1, 0}, {x, 0, 1}});
        tris.push_back({{x, 1, 0}, {x, 1, 1}, {x, 0, 1}});
    }
    const Octree o(tris, octree_options(2, 16));
    for (float sign : {1.0f, -1.0f}) {
        const Ray r{{sign > 0 ? -5.0f : 70.0f, 0.3f, 0.4f}, 0.0f, {sign, 0.0f, -0.0f}, infinity};
        TraversalCounters c;
        const Hit h = o.intersect_counted(r, c);
        ASSERT_TRUE(h.is_hit());
        EXPECT_EQ(h.prim / 2, sign > 0 ? 0u : 63u);
        EXPECT_LT(c.triangles_tested, 12u) << sign;
        EXPECT_LT(c.nodes_visited, 60u) << sign;
    }
}

TEST(Octree, RaysInMidPlanesAndOnCellFaces) {
    // Axis-aligned quads cut by the octree's mid-planes; axis-parallel rays lying exactly in those
    // planes (with +0 and -0 direction components) and through cell corners.
    const std::vector<Triangle> tris = test::axis_aligned_quads(6);
    const Octree o(tris, octree_options(2, 8));
    std::vector<double> planes[3];
    for (int a = 0; a < 3; ++a)
        for (int k = 0; k <= 16; ++k)
            planes[a].push_back(o.root_lo()[a] + (o.root_hi()[a] - o.root_lo()[a]) * k / 16.0);
    std::vector<Ray> rays;
    std::mt19937 rng(48);
    for (int i = 0; i < 1500; ++i) {
        const int axis = i % 3, a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        Vec3 org{}, dir{};
        org[axis] = (i / 3) % 2 ? -1.0f : 2.0f;
        dir[axis] = (i / 3) % 2 ? 1.0f : -1.0f;
        dir[a1] = (i & 8) ? -0.0f : 0.0f;
        dir[a2] = (i & 16) ? -0.0f : 0.0f;
        org[a1] = float(planes[a1][rng() % planes[a1].size()]);
        org[a2] = float(planes[a2][rng() % planes[a2].size()]);
        rays.push_back({org, 0.0f, dir, infinity});
    }
    expect_same_as_brute(o, tris, rays, 100);
}

TEST(Octree, BadOptionsAreRejected) {
    for (auto set : {+[](BuildOptions& o) { o.octree_leaf_size = 0; }, +[](BuildOptions& o) { o.octree_max_depth = -1; },
                     +[](BuildOptions& o) { o.octree_max_depth = 33; }, +[](BuildOptions& o) { o.max_references = 2000; }}) {
        BuildOptions o = octree_options();
        set(o);
        EXPECT_THROW(o.validate(), std::exception);
    }
}

}  // namespace
}  // namespace boxwood
