// Every BVH builder x order policy x kernel, closest hit and any hit, against brute force,
// ray by ray, on a real scan and on synthetic hostile scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <tuple>

#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/bvh/bvh.h"
#include "boxwood/io/import.h"
#include "bvh_checks.h"
#include "synthetic.h"
#include "test_support.h"

namespace boxwood {
namespace {

using test::bounds_of;
using test::check_structure;

/// A scene case: triangles plus the rays to check.
struct Case {
    std::string name;
    std::vector<Triangle> triangles;
    std::vector<Ray> rays;
    bool all_must_hit = false;  // closed mesh: edge/vertex rays and rays from inside
};

const std::vector<Case>& cases() {
    static const std::vector<Case> all = [] {
        std::vector<Case> out;
        {
            Scene bunny = load_scene(test::scene_path("stanford_bunny.obj"));
            Case c{"bunny", bunny.triangles(), {}};
            c.rays = test::camera_rays({-0.0169f, 0.13f, 0.26f}, {-0.0169f, 0.105f, -0.0016f}, {0, 1, 0}, 40.0f, 48, 36);
            auto more = test::random_rays(bounds_of(c.triangles), 600, 7);
            c.rays.insert(c.rays.end(), more.begin(), more.end());
            auto edges = test::rays_at_edges_and_vertices(c.triangles, bounds_of(c.triangles), 400, 8);
            c.rays.insert(c.rays.end(), edges.begin(), edges.end());
            out.push_back(std::move(c));
        }
        for (std::uint32_t seed : {1u, 2u}) {
            Case c{"soup" + std::to_string(seed), test::random_soup(3000, seed), {}};
            c.rays = test::random_rays(bounds_of(c.triangles), 1500, seed + 100);
            out.push_back(std::move(c));
        }
        {
            Case c{"axis_quads", test::axis_aligned_quads(12), {}};
            c.rays = test::axis_parallel_rays(bounds_of(c.triangles), 3000, 5);
            auto more = test::random_rays(bounds_of(c.triangles), 500, 6);
            c.rays.insert(c.rays.end(), more.begin(), more.end());
            out.push_back(std::move(c));
        }
        {
            Case c{"closed_sphere_edges", test::closed_sphere({0.3f, -0.2f, 0.1f}, 1.0f, 3), {}, true};
            c.rays = test::rays_at_edges_and_vertices(c.triangles, bounds_of(c.triangles), 3000, 9);
            auto inside = test::rays_from_point({0.3f, -0.2f, 0.1f}, 1000, 10);
            c.rays.insert(c.rays.end(), inside.begin(), inside.end());
            auto off_center = test::rays_from_point({0.8f, 0.1f, -0.3f}, 1000, 11);
            c.rays.insert(c.rays.end(), off_center.begin(), off_center.end());
            out.push_back(std::move(c));
        }
        {
            // Rays leave a closed cube exactly through shared edges and vertices.
            Case c{"closed_cube_edges", test::closed_cube(8, 0.7f), {}, true};
            c.rays = test::rays_through_edges(c.triangles, {0.35f, 0.3f, 0.4f}, 4000, 18);
            out.push_back(std::move(c));
        }
        {
            Case c{"hostile", test::hostile_triangles(3), {}};
            c.rays = test::random_rays({{0, 0, 0}, {1, 1, 1}}, 1500, 12);
            auto ap = test::axis_parallel_rays({{0, 0, 0}, {1, 1, 1}}, 500, 13);
            c.rays.insert(c.rays.end(), ap.begin(), ap.end());
            out.push_back(std::move(c));
        }
        {
            Case c{"one_triangle", {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {}};
            c.rays = test::random_rays({{0, 0, -0.1f}, {1, 1, 0.1f}}, 500, 14);
            auto ap = test::axis_parallel_rays({{0, 0, 0}, {1, 1, 0}}, 300, 15);
            c.rays.insert(c.rays.end(), ap.begin(), ap.end());
            out.push_back(std::move(c));
        }
        {
            // NaN, inf and zero-direction rays, and empty [tmin, tmax] ranges: all must miss.
            const float nan = std::numeric_limits<float>::quiet_NaN();
            Case c{"invalid_rays", test::random_soup(500, 19), {}};
            for (const Ray& r : test::random_rays(bounds_of(c.triangles), 60, 20)) {
                Ray bad = r;
                bad.org.x = nan;
                c.rays.push_back(bad);
                bad = r;
                bad.dir.y = nan;
                c.rays.push_back(bad);
                bad = r;
                bad.dir.z = -infinity;
                c.rays.push_back(bad);
                bad = r;
                bad.org.y = infinity;
                c.rays.push_back(bad);
                bad = r;
                bad.dir = {0, 0, 0};
                c.rays.push_back(bad);
                bad = r;
                bad.tmin = nan;
                c.rays.push_back(bad);
                bad = r;
                bad.tmin = 2, bad.tmax = 1;
                c.rays.push_back(bad);
            }
            out.push_back(std::move(c));
        }
        {
            Case c{"empty", {}, test::random_rays({{0, 0, 0}, {1, 1, 1}}, 100, 16)};
            out.push_back(std::move(c));
        }
        {
            // Only degenerate triangles: nothing can be hit.
            Case c{"all_degenerate", {{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}}}, {}};
            c.rays = test::random_rays({{0, 0, 0}, {2, 2, 2}}, 100, 17);
            out.push_back(std::move(c));
        }
        return out;
    }();
    return all;
}

/// Brute-force answers per case, computed once.
struct Reference {
    std::vector<Hit> hits;
    std::vector<std::uint8_t> occluded;
    std::vector<std::uint8_t> occluded_short;  // with tmax just below the closest hit
};

const Reference& reference(std::size_t case_index, TriangleTest test) {
    static std::map<std::pair<std::size_t, int>, Reference> cache;
    auto key = std::make_pair(case_index, int(test));
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    const Case& c = cases()[case_index];
    BruteForce brute(c.triangles, test);
    Reference ref;
    for (const Ray& r : c.rays) {
        ref.hits.push_back(brute.intersect(r));
        ref.occluded.push_back(brute.occluded(r));
        Ray shorter = r;
        if (ref.hits.back().is_hit()) shorter.tmax = ref.hits.back().t * 0.999f;
        ref.occluded_short.push_back(brute.occluded(shorter));
    }
    return cache[key] = std::move(ref);
}

bool same_t(float a, float b) { return std::fabs(a - b) <= 1e-5f * std::max(1.0f, std::fabs(b)); }

using Config = std::tuple<std::string, TraversalOrder, TraversalKernel>;

class BvhVsBrute : public ::testing::TestWithParam<Config> {};

void check_case(std::size_t ci, const BuildOptions& options) {
    const Case& c = cases()[ci];
    const Reference& ref = reference(ci, options.triangle_test);
    Bvh bvh(c.triangles, options);
    check_structure(bvh, c.triangles, options.leaf_size, options.builder.find("sah") != std::string::npos);
    std::size_t mismatches = 0, hits = 0, near_ties = 0;
    for (std::size_t i = 0; i < c.rays.size(); ++i) {
        const Ray& r = c.rays[i];
        const Hit got = bvh.intersect(r);
        const Hit& want = ref.hits[i];
        // Exact agreement: the BVH visits every box that could hold a hit at t <= the closest
        // so far (conservative slab test) and breaks exact ties by the lowest primitive id, as
        // brute force does, so prim, t, u and v must be bit-identical.
        bool ok = got.prim == want.prim && (!want.is_hit() || (got.t == want.t && got.u == want.u && got.v == want.v));
        if (!ok && got.is_hit() == want.is_hit() && want.is_hit() && same_t(got.t, want.t)) ++near_ties;
        TraversalCounters counters;
        const Hit counted = bvh.intersect_counted(r, counters);
        ok = ok && counted.prim == got.prim && counted.t == got.t;
        ok = ok && bvh.occluded(r) == bool(ref.occluded[i]);
        Ray shorter = r;
        if (want.is_hit()) shorter.tmax = want.t * 0.999f;
        ok = ok && bvh.occluded(shorter) == bool(ref.occluded_short[i]);
        if (c.all_must_hit) {
            EXPECT_TRUE(want.is_hit()) << c.name << " ray " << i << ": brute force let a ray through";
            EXPECT_TRUE(got.is_hit()) << c.name << " ray " << i << ": bvh let a ray through";
        }
        hits += want.is_hit();
        if (!ok && ++mismatches <= 5) {
            ADD_FAILURE() << c.name << " ray " << i << " org (" << r.org.x << "," << r.org.y << "," << r.org.z
                          << ") dir (" << r.dir.x << "," << r.dir.y << "," << r.dir.z << ") want prim "
                          << want.prim << " t " << want.t << " got prim " << got.prim << " t " << got.t;
        }
    }
    EXPECT_EQ(mismatches, 0u) << c.name << ": " << mismatches << " of " << c.rays.size() << " rays differ ("
                              << near_ties << " of them hit another triangle at nearly the same t)";
    // A reference check that hits nothing proves little: the synthetic cases are built to be hit.
    if (c.name == "invalid_rays") {
        EXPECT_EQ(hits, 0u);
    } else if (!c.triangles.empty() && c.name != "all_degenerate") {
        EXPECT_GT(hits, c.rays.size() / 10) << c.name;
    }
}

TEST_P(BvhVsBrute, AgreesRayByRay) {
    auto [builder, order, kernel] = GetParam();
    for (int leaf_size : {1, 4}) {
        BuildOptions options;
        options.builder = builder;
        options.order = order;
        options.kernel = kernel;
        options.leaf_size = leaf_size;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            SCOPED_TRACE(cases()[ci].name + " leaf_size " + std::to_string(leaf_size));
            check_case(ci, options);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(
    AllConfigs, BvhVsBrute,
    ::testing::Combine(::testing::Values("median-alternate", "median-longest", "sweep-sah", "binned-sah"),
                       ::testing::Values(TraversalOrder::distance, TraversalOrder::split_axis_sign,
                                         TraversalOrder::centroid_axis),
                       ::testing::Values(TraversalKernel::iterative, TraversalKernel::recursive)),
    [](const auto& info) {
        std::string name = std::get<0>(info.param) + "_" + to_string(std::get<1>(info.param)) + "_" +
                           to_string(std::get<2>(info.param));
        for (char& ch : name)
            if (ch == '-') ch = '_';
        return name;
    });

TEST(BvhVsBruteMollerTrumbore, AgreesOnSoupAndBunny) {
    for (const char* builder : {"binned-sah", "median-longest"}) {
        BuildOptions options;
        options.builder = builder;
        options.triangle_test = TriangleTest::moller_trumbore;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            if (cases()[ci].all_must_hit) continue;  // Moller-Trumbore is not watertight
            SCOPED_TRACE(cases()[ci].name + std::string(" ") + builder);
            check_case(ci, options);
        }
    }
}

TEST(BvhVsBrute, BinnedSahBinCountsAgree) {
    for (int bins : {2, 8, 256}) {
        BuildOptions options;
        options.bins = bins;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            SCOPED_TRACE(cases()[ci].name + " bins " + std::to_string(bins));
            check_case(ci, options);
        }
    }
}

}  // namespace
}  // namespace boxwood
