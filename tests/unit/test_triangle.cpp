// Ray-triangle tests: watertightness on a closed mesh, barycentrics, t range, -0.0 and
// axis-parallel directions, huge coordinates, invalid rays; is_valid_ray against its definition.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <random>

#include "boxwood/accel/brute_force.h"
#include "boxwood/geometry/intersect_triangle.h"
#include "synthetic.h"

namespace boxwood {
namespace {

bool hit_watertight(const Ray& r, const Triangle& t, TriangleHit& h) {
    return intersect_watertight(r, WatertightRay(r), t, r.tmax, h);
}

TEST(Triangle, WatertightHitsWithBarycentricsAndT) {
    const Triangle tri{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
    // d is not unit length: t is measured in units of |d|.
    const Ray r{{0.5f, 0.25f, 4.0f}, 0.0f, {0, 0, -2.0f}, infinity};
    for (bool mt : {false, true}) {
        TriangleHit h{};
        ASSERT_TRUE(mt ? intersect_moller_trumbore(r, tri, r.tmax, h) : hit_watertight(r, tri, h));
        EXPECT_FLOAT_EQ(h.t, 2.0f);
        EXPECT_FLOAT_EQ(h.u, 0.25f);   // weight of p1 (x / 2)
        EXPECT_FLOAT_EQ(h.v, 0.125f);  // weight of p2 (y / 2)
    }
}

TEST(Triangle, DoubleSidedAndRespectsTmin) {
    const Triangle tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    TriangleHit h;
    EXPECT_TRUE(hit_watertight({{0.2f, 0.2f, -1}, 0, {0, 0, 1}, infinity}, tri, h));   // from behind
    EXPECT_FALSE(hit_watertight({{0.2f, 0.2f, 1}, 0, {0, 0, 1}, infinity}, tri, h));   // pointing away
    EXPECT_FALSE(hit_watertight({{0.2f, 0.2f, 1}, 0, {0, 0, -1}, 0.5f}, tri, h));      // beyond tmax
    EXPECT_FALSE(hit_watertight({{0.2f, 0.2f, 1}, 1.5f, {0, 0, -1}, 9}, tri, h));      // before tmin
    EXPECT_TRUE(hit_watertight({{0.2f, 0.2f, 1}, 1.0f, {0, 0, -1}, 1.0f}, tri, h));    // t == tmin == tmax
    EXPECT_FALSE(hit_watertight({{1.2f, 0.2f, 1}, 0, {0, 0, -1}, infinity}, tri, h));  // outside
}

TEST(Triangle, NegativeZeroDirectionComponents) {
    const Triangle tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (float zx : {0.0f, -0.0f})
        for (float zy : {0.0f, -0.0f}) {
            TriangleHit h;
            EXPECT_TRUE(hit_watertight({{0.3f, 0.3f, 1}, 0, {zx, zy, -1}, infinity}, tri, h)) << zx << " " << zy;
            EXPECT_FLOAT_EQ(h.t, 1.0f);
        }
}

TEST(Triangle, WatertightOnClosedMeshMollerTrumboreLeaks) {
    // Rays from inside a closed cube through its shared edges and vertices. The watertight test
    // must never let one through; Moller-Trumbore does (which is why it is not the default, and
    // which shows this test can fail).
    const auto tris = test::closed_cube(10, 0.7f);
    const auto rays = test::rays_through_edges(tris, {0.35f, 0.35f, 0.35f}, 50000, 31);
    BruteForce watertight(tris, TriangleTest::watertight), mt(tris, TriangleTest::moller_trumbore);
    std::size_t leaks_watertight = 0, leaks_mt = 0;
    for (const Ray& r : rays) {
        leaks_watertight += !watertight.intersect(r).is_hit();
        leaks_mt += !mt.intersect(r).is_hit();
    }
    EXPECT_EQ(leaks_watertight, 0u);
    EXPECT_GT(leaks_mt, 0u);
}

TEST(Triangle, HugeTrianglesGiveAccurateT) {
    // A plane x = 0.25 made of a triangle 1e7 wide; float cancellation would garble t.
    const Triangle tri{{0.25f, -1e7f, -1e7f}, {0.25f, 1e7f, -1e7f}, {0.25f, 0, 1e7f}};
    const Ray r{{0.1198f, 0.9058f, 0.8429f}, 0, {0.38f, -0.4346f, -0.6402f}, infinity};
    TriangleHit h;
    ASSERT_TRUE(hit_watertight(r, tri, h));
    EXPECT_NEAR(h.t, (0.25 - 0.1198) / 0.38, 1e-5);
    // Coordinates whose float products overflow are handled in double.
    const Triangle giant{{1e30f, -1e30f, 2}, {1e30f, 1e30f, 2}, {-1e30f, 0, 2}};
    ASSERT_TRUE(hit_watertight({{0, 0, 0}, 0, {0, 0, 1}, infinity}, giant, h));
    EXPECT_FLOAT_EQ(h.t, 2.0f);
}

TEST(Triangle, InvalidRaysNeverHit) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<Triangle> tris = test::random_soup(200, 32);
    BruteForce brute(tris, TriangleTest::watertight);
    const std::vector<Ray> invalid = {
        {{nan, 0.5f, 0.5f}, 0, {1, 0, 0}, infinity},      {{0.5f, 0.5f, -1}, 0, {0, nan, 1}, infinity},
        {{0.5f, 0.5f, -1}, 0, {0, 0, infinity}, infinity}, {{infinity, 0.5f, 0.5f}, 0, {-1, 0, 0}, infinity},
        {{0.5f, 0.5f, 0.5f}, 0, {0, 0, 0}, infinity},      {{0.5f, 0.5f, -1}, nan, {0, 0, 1}, infinity},
        {{0.5f, 0.5f, -1}, 0, {0, 0, 1}, nan},             {{0.5f, 0.5f, -1}, 5, {0, 0, 1}, 1},
    };
    for (const Ray& r : invalid) {
        EXPECT_FALSE(brute.intersect(r).is_hit());
        EXPECT_FALSE(brute.occluded(r));
    }
}

TEST(Triangle, DoubleFallbackAcceptsATieAtTmax) {
    // Two fan triangles of a 120000-long polygon; the ray meets their shared edge region at
    // t = 2 exactly in float, through the double-precision path. Each must still hit when tmax
    // is the other's t (the closest-hit search passes the best t so far as tmax), else the
    // lowest-id tie break depends on which one is tested first (found by fuzz_obj).
    const Triangle a{{120000, 0, 0}, {-1.7071f, 0.7072f, 0}, {-1.2f, 0.0001f, 0}};
    const Triangle b{{120000, 0, 0}, {-1.2f, 0.0001f, 0}, {-0.7072f, -0.707f, 0}};
    const Ray ray{{59999.5f, -1, 2}, 0, {-1, 0.5f, -1}, infinity};
    const TriangleTester<TriangleTest::watertight> tester(ray);
    TriangleHit ha, hb;
    ASSERT_TRUE(tester(ray, a, infinity, ha));
    ASSERT_TRUE(tester(ray, b, infinity, hb));
    EXPECT_EQ(ha.t, hb.t);
    TriangleHit again;
    EXPECT_TRUE(tester(ray, a, hb.t, again));
    EXPECT_TRUE(tester(ray, b, ha.t, again));
}

/// Whether a triangle is hit must depend on tmax only through t <= tmax: a hit found with
/// tmax = inf is found again, with the same t, u and v, with tmax = that t (the closest-hit
/// search passes the best t so far as tmax, and ties go to the lowest primitive id), and not with
/// tmax just below it. Moller-Trumbore tests u, v and t on their products with det before it
/// divides; a product test against tmax as well would break the first half at the rounding.
template <TriangleTest Test>
void expect_acceptance_is_t_le_tmax() {
    // Rays aimed at the unit cube, where all but the huge hostile triangles lie.
    std::vector<Triangle> tris = test::random_soup(200, 7);
    const BBox box = test::bounds_of(tris);
    const std::vector<Triangle> hostile = test::hostile_triangles(8);
    tris.insert(tris.end(), hostile.begin(), hostile.end());
    std::vector<Ray> rays = test::random_rays(box, 400, 9);
    const std::vector<Ray> edge_rays = test::rays_at_edges_and_vertices(tris, box, 400, 10);
    rays.insert(rays.end(), edge_rays.begin(), edge_rays.end());
    int hits = 0;
    for (const Ray& ray : rays) {
        const TriangleTester<Test> tester(ray);
        for (const Triangle& tri : tris) {
            TriangleHit h, again;
            if (!tester(ray, tri, infinity, h)) continue;
            ++hits;
            ASSERT_TRUE(tester(ray, tri, h.t, again)) << "t " << h.t;
            EXPECT_EQ(again.t, h.t);
            EXPECT_EQ(again.u, h.u);
            EXPECT_EQ(again.v, h.v);
            if (h.t > ray.tmin) {
                EXPECT_FALSE(tester(ray, tri, std::nextafter(h.t, -infinity), again)) << "t " << h.t;
            }
        }
    }
    EXPECT_GT(hits, 100);
}

TEST(Triangle, AcceptanceDependsOnTmaxOnlyThroughT) {
    expect_acceptance_is_t_le_tmax<TriangleTest::watertight>();
    expect_acceptance_is_t_le_tmax<TriangleTest::moller_trumbore>();
}

}  // namespace
}  // namespace boxwood

namespace boxwood {
namespace {

/// The readable definition that is_valid_ray's bit tricks must match.
bool valid_by_definition(const Ray& r) {
    return is_finite(r.org) && is_finite(r.dir) && !(r.dir == Vec3{0, 0, 0}) && !std::isnan(r.tmin) &&
           !std::isnan(r.tmax);
}

TEST(Triangle, ShearIsTheFloatQuotient) {
    // WatertightRay rounds its double shear to float: that must be the float division itself,
    // on ordinary, huge, tiny and denormal components of both signs.
    std::mt19937 rng(77);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const float special[] = {1.4e-45f, 4.6e-41f, 1.1754944e-38f, 1e-30f, 3.3e-7f, 1.0f, 0.1f, 7.0f, 1e20f, 3.4e38f};
    auto component = [&] {
        const std::uint32_t pick = rng() % 4;
        float v = pick == 0 ? special[rng() % std::size(special)] : u(rng) * std::ldexp(1.0f, int(rng() % 200) - 100);
        if (pick == 1) v = std::bit_cast<float>(std::uint32_t(rng() % 0x7f800000u));  // any finite bits
        return rng() % 2 ? -v : v;
    };
    for (int i = 0; i < 300000; ++i) {
        const Ray r{{0, 0, 0}, 0.0f, {component(), component(), component()}, infinity};
        if (!is_valid_ray(r)) continue;
        const WatertightRay w(r);
        const float dz = r.dir[w.kz];
        ASSERT_EQ(std::bit_cast<std::uint32_t>(w.sx), std::bit_cast<std::uint32_t>(r.dir[w.kx] / dz)) << i;
        ASSERT_EQ(std::bit_cast<std::uint32_t>(w.sy), std::bit_cast<std::uint32_t>(r.dir[w.ky] / dz)) << i;
        ASSERT_EQ(std::bit_cast<std::uint32_t>(w.sz), std::bit_cast<std::uint32_t>(1.0f / dz)) << i;
    }
}

TEST(Ray, ValidityMatchesTheDefinition) {
    const float specials[] = {0.0f,      -0.0f,     1.0f,      -2.5f,     infinity, -infinity,
                              std::numeric_limits<float>::quiet_NaN(),     -std::numeric_limits<float>::quiet_NaN(),
                              1e-45f,    -1e-45f,   3.4e38f,   1e-38f};
    std::mt19937 rng(7);
    int valid = 0, invalid = 0;
    for (int i = 0; i < 200000; ++i) {
        float f[8];
        for (float& x : f) {
            if (rng() % 2) {
                x = specials[rng() % std::size(specials)];
            } else {
                const std::uint32_t bits = rng();
                std::memcpy(&x, &bits, 4);
            }
        }
        Ray r;
        std::memcpy(&r, f, sizeof r);
        const bool want = valid_by_definition(r);
        ASSERT_EQ(is_valid_ray(r), want) << r.org.x << " " << r.org.y << " " << r.org.z << " " << r.tmin << " "
                                         << r.dir.x << " " << r.dir.y << " " << r.dir.z << " " << r.tmax;
        (want ? valid : invalid)++;
    }
    EXPECT_GT(valid, 1000);  // both outcomes are exercised
    EXPECT_GT(invalid, 1000);
}

}  // namespace
}  // namespace boxwood
