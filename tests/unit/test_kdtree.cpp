// The kD-tree's structure after every build: every non-degenerate triangle reachable from each
// of its points, the depth and reference caps respected (also on adversarial input), stats equal
// to a recount, and option validation. Exactness against brute force is in
// tests/property/test_accel_vs_brute.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "boxwood/accel/bih/bih.h"
#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/kdtree/kdtree.h"
#include "boxwood/core/error.h"
#include "synthetic.h"

namespace boxwood {
namespace {

struct Recount {
    std::uint64_t nodes = 0, leaves = 0, max_depth = 0, references = 0;
    double sah = 0.0;
};

double area(const BBox& b) { return b.surface_area(); }

/// Walks the tree from the root cell, checking node links and recounting the stats.
void walk(const KdTree& kd, std::uint32_t index, const BBox& cell, std::uint64_t depth, Recount& r,
          double root_area) {
    ASSERT_LT(index, kd.nodes().size());
    const KdNode& node = kd.nodes()[index];
    r.nodes++;
    r.max_depth = std::max(r.max_depth, depth);
    if (node.is_leaf()) {
        r.leaves++;
        r.references += node.count();
        r.sah += area(cell) / root_area * double(node.count());
        ASSERT_LE(std::uint64_t(node.first()) + node.count(), kd.references().size());
        for (std::uint32_t i = node.first(); i < node.first() + node.count(); ++i)
            ASSERT_LT(kd.references()[i], kd.triangles().size());
        return;
    }
    r.sah += area(cell) / root_area;
    const int a = node.axis();
    const float p = node.split();
    // Splits lie strictly inside the cell (no empty, flat children).
    ASSERT_GT(p, cell.lo[a]);
    ASSERT_LT(p, cell.hi[a]);
    ASSERT_GT(node.right_child(), index + 1);
    BBox left = cell, right = cell;
    left.hi[a] = p;
    right.lo[a] = p;
    walk(kd, index + 1, left, depth + 1, r, root_area);
    walk(kd, node.right_child(), right, depth + 1, r, root_area);
}

/// Leaves whose closed cell contains `point` (several when it lies on split planes).
void leaves_at(const KdTree& kd, std::uint32_t index, Vec3 point, std::vector<std::uint32_t>& out) {
    const KdNode& node = kd.nodes()[index];
    if (node.is_leaf()) {
        out.push_back(index);
        return;
    }
    const float x = point[node.axis()], p = node.split();
    if (x <= p) leaves_at(kd, index + 1, point, out);
    if (x >= p) leaves_at(kd, node.right_child(), point, out);
}

/// Every point of a triangle must lie in some leaf that references the triangle, or a ray
/// hitting it there would miss it. Checked on vertices, edge points and random interior points.
void check_coverage(const KdTree& kd) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    std::size_t checked = 0;
    for (std::uint32_t t = 0; t < kd.triangles().size(); ++t) {
        const Triangle& tri = kd.triangles()[t];
        std::vector<Vec3> points = {tri.p0, tri.p1, tri.p2, (tri.p0 + tri.p1) * 0.5f, (tri.p1 + tri.p2) * 0.5f,
                                    tri.centroid()};
        for (int i = 0; i < 6; ++i) {
            float u = uniform(rng), v = uniform(rng);
            if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
            points.push_back(tri.p0 * (1.0f - u - v) + tri.p1 * u + tri.p2 * v);
        }
        for (const Vec3& p : points) {
            if (!kd.bounds().contains(BBox::of_point(p))) continue;  // rounding of the interpolation
            std::vector<std::uint32_t> leaves;
            leaves_at(kd, 0, p, leaves);
            bool found = false;
            for (std::uint32_t leaf : leaves) {
                const KdNode& node = kd.nodes()[leaf];
                const auto* begin = kd.references().data() + node.first();
                found = found || std::find(begin, begin + node.count(), t) != begin + node.count();
            }
            ++checked;
            ASSERT_TRUE(found) << "triangle " << kd.prim_ids()[t] << " is missing from the leaf at (" << p.x << ","
                               << p.y << "," << p.z << ")";
        }
    }
    EXPECT_GE(checked, kd.triangles().size() * 6);
}

void check_structure(const KdTree& kd, const std::vector<Triangle>& input) {
    const AccelStats s = kd.stats();
    EXPECT_EQ(s.accel, "kdtree");
    EXPECT_EQ(s.builder, "");
    EXPECT_EQ(s.triangles, input.size());
    std::uint64_t degenerate = 0;
    for (const Triangle& t : input) degenerate += is_degenerate(t);
    EXPECT_EQ(s.degenerate, degenerate);
    EXPECT_EQ(kd.triangles().size(), input.size() - degenerate);
    if (kd.triangles().empty()) {
        EXPECT_TRUE(kd.nodes().empty());
        EXPECT_EQ(s.nodes, 0u);
        return;
    }
    Recount r;
    walk(kd, 0, kd.bounds(), 0, r, area(kd.bounds()));
    EXPECT_EQ(r.nodes, kd.nodes().size()) << "unreachable nodes";
    EXPECT_EQ(s.nodes, r.nodes);
    EXPECT_EQ(s.leaves, r.leaves);
    EXPECT_EQ(s.nodes, 2 * s.leaves - 1);
    EXPECT_EQ(s.max_depth, r.max_depth);
    EXPECT_LE(s.max_depth, s.depth_limit);
    EXPECT_LE(s.depth_limit, 64u);
    EXPECT_EQ(s.references, r.references);
    EXPECT_EQ(s.references, kd.references().size());
    EXPECT_NEAR(s.sah_cost, r.sah, 1e-9 * r.sah);
    EXPECT_EQ(s.bytes, kd.nodes().size() * 8 + kd.references().size() * 4 + kd.triangles().size() * 40);
    // Every non-degenerate triangle referenced at least once, each id once, with its triangle.
    std::set<std::uint32_t> referenced(kd.references().begin(), kd.references().end());
    EXPECT_EQ(referenced.size(), kd.triangles().size());
    std::set<std::uint32_t> ids(kd.prim_ids().begin(), kd.prim_ids().end());
    EXPECT_EQ(ids.size(), kd.triangles().size());
    for (std::size_t i = 0; i < kd.triangles().size(); ++i) {
        const std::uint32_t id = kd.prim_ids()[i];
        ASSERT_LT(id, input.size());
        EXPECT_FALSE(is_degenerate(input[id]));
        EXPECT_EQ(std::memcmp(&kd.triangles()[i], &input[id], sizeof(Triangle)), 0);
    }
    check_coverage(kd);
}

std::vector<Triangle> sorted_along_x(int n) {
    std::vector<Triangle> tris;
    for (int i = 0; i < n; ++i) {
        const float x = float(i) * 0.01f;
        tris.push_back({{x, 0, 0}, {x + 0.005f, 1, 0}, {x, 0, 1}});
    }
    return tris;
}

/// Many huge triangles crossing the whole scene in every direction around small ones: each
/// split would copy nearly all of them into both children.
std::vector<Triangle> overlapping_huge(int n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<Triangle> tris = test::random_soup(std::size_t(n), seed);
    for (int i = 0; i < n; ++i) {
        const Vec3 c{u(rng) * 0.1f + 0.5f, u(rng) * 0.1f + 0.5f, u(rng) * 0.1f + 0.5f};
        tris.push_back({c + Vec3{u(rng), u(rng), u(rng)} * 50.0f, c + Vec3{u(rng), u(rng), u(rng)} * 50.0f,
                        c + Vec3{u(rng), u(rng), u(rng)} * 50.0f});
    }
    return tris;
}

TEST(KdTreeStructure, SyntheticScenes) {
    std::vector<std::pair<std::string, std::vector<Triangle>>> scenes = {
        {"soup", test::random_soup(3000, 21)},
        {"quads", test::axis_aligned_quads(6)},
        {"sphere", test::closed_sphere({0, 0, 0}, 1, 3)},
        {"cube", test::closed_cube(6, 2.0f)},
        {"hostile", test::hostile_triangles(22)},
        {"one", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}},
        {"empty", {}},
        {"degenerate", {{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}}},
        {"identical", std::vector<Triangle>(300, Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})},
        {"sorted", sorted_along_x(3000)},
        {"huge", overlapping_huge(300, 5)},
    };
    for (const auto& [name, tris] : scenes) {
        SCOPED_TRACE(name);
        BuildOptions options;
        options.accel = "kdtree";
        KdTree kd(tris, options);
        check_structure(kd, tris);
    }
}

TEST(KdTreeStructure, SplitsWhereSahSaysSo) {
    // A soup must be subdivided well below brute force's SAH cost (= triangle count), and one
    // isolated triangle must stay a single leaf.
    const auto soup = test::random_soup(3000, 3);
    BuildOptions options;
    options.accel = "kdtree";
    KdTree kd(soup, options);
    EXPECT_GT(kd.stats().leaves, 100u);
    EXPECT_LT(kd.stats().sah_cost, 0.1 * 3000);
    const std::vector<Triangle> one = {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
    EXPECT_EQ(KdTree(one, options).stats().nodes, 1u);
}

TEST(KdTreeStructure, DepthCapIsRespectedAndReported) {
    const auto soup = test::random_soup(3000, 4);
    for (int cap : {1, 3, 6}) {
        BuildOptions options;
        options.accel = "kdtree";
        options.kd_max_depth = cap;
        KdTree kd(soup, options);
        SCOPED_TRACE(cap);
        check_structure(kd, soup);
        EXPECT_EQ(kd.stats().depth_limit, std::uint64_t(cap));
        EXPECT_EQ(kd.stats().max_depth, std::uint64_t(cap));
        EXPECT_GT(kd.stats().depth_limit_leaves, 0u);
    }
    BuildOptions automatic;
    automatic.accel = "kdtree";
    KdTree kd(soup, automatic);
    EXPECT_EQ(kd.stats().depth_limit, std::uint64_t(std::lround(8 + 1.3 * std::log2(3000.0))));
}

TEST(KdTreeStructure, ReferenceCapBoundsMemoryOnAdversarialInput) {
    const auto tris = overlapping_huge(1000, 9);
    for (float cap : {1.0f, 1.5f, 3.0f, 8.0f}) {
        BuildOptions options;
        options.accel = "kdtree";
        options.kd_max_references = cap;
        // Encourage splitting at any price: a tiny traversal cost and the largest empty bonus.
        options.sah_traversal_cost = 0.0f;
        options.kd_empty_bonus = 0.99f;
        options.kd_max_depth = 64;
        KdTree kd(tris, options);
        SCOPED_TRACE(cap);
        check_structure(kd, tris);
        EXPECT_LE(double(kd.stats().references), double(cap) * double(tris.size()));
        if (cap <= 3.0f) {
            EXPECT_GT(kd.stats().reference_limit_leaves, 0u);
        }
        // Nodes are bounded through the references too: every empty leaf hangs off a chain
        // (at most the depth cap long) above a non-empty one, so nodes <= 2 * 65 * references.
        EXPECT_LE(kd.stats().nodes, 2 * 65 * kd.stats().references);
    }
}

TEST(KdTreeAndBih, RayIntervalsOfAnySignMatchBruteForce) {
    // tmin < 0 (the segment behind the origin: the ray crosses planes at negative t), tmin > 0
    // (starting past some cells) and tmax ending inside cells, on a soup and on axis quads.
    std::vector<std::vector<Triangle>> scenes = {test::random_soup(2000, 11), test::axis_aligned_quads(5)};
    for (const auto& tris : scenes) {
        const BBox box = test::bounds_of(tris);
        std::vector<Ray> rays = test::random_rays(box, 3000, 5);
        const auto parallel = test::axis_parallel_rays(box, 1000, 6);
        rays.insert(rays.end(), parallel.begin(), parallel.end());
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> u(-2.0f, 2.0f);
        const float scale = std::max({box.extent().x, box.extent().y, box.extent().z});
        for (Ray& r : rays) {
            const float a = u(rng) * scale / length(r.dir), b = u(rng) * scale / length(r.dir);
            r.tmin = std::min(a, b);
            r.tmax = std::max(a, b);
        }
        const BruteForce brute(tris, TriangleTest::watertight);
        for (const char* name : {"kdtree", "bih"}) {
            BuildOptions options;
            options.accel = name;
            const auto accel = build_accel(tris, options);
            std::size_t differing = 0, hits = 0, negative_hits = 0;
            for (const Ray& r : rays) {
                const Hit want = brute.intersect(r), got = accel->intersect(r);
                hits += want.is_hit();
                negative_hits += want.is_hit() && want.t < 0.0f;
                const bool same = want.prim == got.prim &&
                                  (!want.is_hit() || (want.t == got.t && want.u == got.u && want.v == got.v));
                differing += !same || brute.occluded(r) != accel->occluded(r);
            }
            EXPECT_EQ(differing, 0u) << name;
            EXPECT_GT(negative_hits, 20u) << name << ": the case must hit behind origins";
            EXPECT_GT(hits, rays.size() / 20) << name;
        }
    }
}

TEST(KdTreeStructure, OptionsAreValidated) {
    auto bad = [](auto set) {
        BuildOptions o;
        o.accel = "kdtree";
        set(o);
        EXPECT_THROW(o.validate(), InvalidArgument);
    };
    bad([](BuildOptions& o) { o.kd_max_depth = -1; });
    bad([](BuildOptions& o) { o.kd_max_depth = 65; });
    bad([](BuildOptions& o) { o.kd_max_references = 0.5f; });
    bad([](BuildOptions& o) { o.kd_max_references = NAN; });
    bad([](BuildOptions& o) { o.kd_empty_bonus = 1.0f; });
    bad([](BuildOptions& o) { o.kd_empty_bonus = -0.1f; });
    BuildOptions ok;
    ok.accel = "kdtree";
    ok.builder = "not-a-bvh-builder";  // ignored by structures without builders
    EXPECT_NO_THROW(ok.validate());
    const auto accel = build_accel(test::random_soup(10, 1), ok);
    EXPECT_EQ(accel->stats().accel, "kdtree");
    EXPECT_EQ(accel->stats().builder, "");
}

}  // namespace
}  // namespace boxwood
