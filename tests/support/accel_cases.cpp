// The cases every accelerator is checked on, and the exact comparison against brute force.
#include "accel_cases.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <map>
#include <random>

#include "boxwood/accel/brute_force.h"
#include "boxwood/io/import.h"
#include "synthetic.h"
#include "test_support.h"

namespace boxwood::test {

namespace {

using Case = AccelCase;

}  // namespace

const std::vector<AccelCase>& accel_cases() {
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
            c.real_scan = true;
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
        {
            // Long thin triangles that cross the whole scene (they straddle every cell and
            // every split plane of a space subdivision) among small ones.
            Case c{"straddlers", test::random_soup(2000, 21), {}};
            std::mt19937 rng(22);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            for (int i = 0; i < 150; ++i) {
                const int axis = i % 3;
                Vec3 a{u01(rng), u01(rng), u01(rng)}, b = a, p = a;
                a[axis] = -0.2f, b[axis] = 1.2f;
                p[(axis + 1) % 3] += 0.01f + 0.02f * u01(rng);
                c.triangles.push_back({a, b, p});
            }
            c.rays = test::random_rays(bounds_of(c.triangles), 1500, 23);
            auto ap = test::axis_parallel_rays(bounds_of(c.triangles), 500, 24);
            c.rays.insert(c.rays.end(), ap.begin(), ap.end());
            out.push_back(std::move(c));
        }
        {
            // Rays that end (or start) inside the scene, often in a cell before the triangle
            // they would hit: an accelerator must not report a hit beyond tmax or before tmin.
            Case c{"short_rays", test::random_soup(3000, 25), {}};
            std::mt19937 rng(26);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            for (Ray r : test::random_rays(bounds_of(c.triangles), 2000, 27)) {
                const float length = 2.0f * u01(rng);
                r.tmin = (rng() % 3 == 0) ? length * u01(rng) : 0.0f;
                r.tmax = r.tmin + length;
                c.rays.push_back(r);
            }
            out.push_back(std::move(c));
        }
        {
            // A teapot in a stadium: a small dense mesh inside a huge, nearly empty closed box.
            Case c{"teapot_in_stadium", test::closed_sphere({0.3f, 0.2f, 0.1f}, 0.01f, 4), {}};
            for (Triangle t : test::closed_cube(2, 2000.0f)) {
                for (Vec3* v : {&t.p0, &t.p1, &t.p2}) *v = *v - Vec3{1000.0f, 1000.0f, 1000.0f};
                c.triangles.push_back(t);
            }
            c.rays = test::random_rays({{0.29f, 0.19f, 0.09f}, {0.31f, 0.21f, 0.11f}}, 1500, 28);
            auto edges = test::rays_at_edges_and_vertices(c.triangles, bounds_of(c.triangles), 500, 29);
            c.rays.insert(c.rays.end(), edges.begin(), edges.end());
            auto walls = test::rays_from_point({5.0f, -3.0f, 7.0f}, 300, 30);
            c.rays.insert(c.rays.end(), walls.begin(), walls.end());
            out.push_back(std::move(c));
        }
        {
            // Triangles sorted along x (the worst input order for naive builds): a long ribbon.
            Case c{"sorted_along_x", {}, {}};
            for (int i = 0; i < 4000; ++i) {
                const float x = 0.001f * float(i);
                c.triangles.push_back({{x, 0, 0}, {x + 0.0015f, 0, 0.2f}, {x, 0.1f + 0.05f * std::sin(x * 9.0f), 0.1f}});
            }
            c.rays = test::random_rays(bounds_of(c.triangles), 1500, 31);
            auto ap = test::axis_parallel_rays(bounds_of(c.triangles), 500, 32);
            c.rays.insert(c.rays.end(), ap.begin(), ap.end());
            out.push_back(std::move(c));
        }
        {
            // A fan of long thin triangles (one vertex 120000 away) whose shared edges the rays
            // meet at exactly representable t, through the double-precision path of the
            // watertight test: exact ties between neighbours (found by fuzz_obj).
            const Vec3 v[8] = {{120000, 0, 0}, {0.7071f, 0.7071f, 0}, {0, 1, 0}, {-1.7071f, 0.7072f, 0},
                               {-1.2f, 0.0001f, 0}, {-0.7072f, -0.707f, 0}, {-5.0001f, -1, 0}, {0.707f, -0.7072f, 0}};
            Case c{"huge_fan_ties", {}, {}};
            for (int i = 1; i + 1 < 8; ++i) c.triangles.push_back({v[0], v[i], v[i + 1]});
            const BBox box = bounds_of(c.triangles);
            const Vec3 center = (box.lo + box.hi) * 0.5f;
            for (int i = 0; i < 8; ++i) {
                const Vec3 dir{float((i & 1) ? 1 : -1), float((i & 2) ? 0.5f : -0.7f), float((i & 4) ? 0.3f : -1)};
                c.rays.push_back({center - dir * 2.0f, 0.0f, dir, infinity});
            }
            // Rays from a few units away to random points of the fan.
            std::mt19937 rng(33);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            for (int i = 0; i < 400; ++i) {
                const Triangle& t = c.triangles[std::size_t(i) % c.triangles.size()];
                float a = u01(rng), b = u01(rng);
                if (a + b > 1) a = 1 - a, b = 1 - b;
                const Vec3 p = t.p0 + (t.p1 - t.p0) * a + (t.p2 - t.p0) * b;
                const Vec3 from = p + Vec3{4 * u01(rng) - 2, 4 * u01(rng) - 2, 1 + 2 * u01(rng)} * (i % 2 ? 1.0f : -1.0f);
                c.rays.push_back({from, 0.0f, p - from, infinity});
            }
            auto edges = test::rays_at_edges_and_vertices(c.triangles, box, 400, 34);
            c.rays.insert(c.rays.end(), edges.begin(), edges.end());
            out.push_back(std::move(c));
        }
        {
            // tmin < 0: hits behind the origin count (t in [tmin, tmax]); the closest is the most
            // negative one. Axis-parallel rays with -0.0 components too (found by fuzz_rays).
            Case c{"negative_tmin", test::random_soup(1500, 35), {}};
            std::mt19937 rng(36);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            auto rays = test::random_rays(bounds_of(c.triangles), 800, 37);
            auto ap = test::axis_parallel_rays(bounds_of(c.triangles), 400, 38);
            rays.insert(rays.end(), ap.begin(), ap.end());
            for (Ray r : rays) {
                r.org = {u01(rng), u01(rng), u01(rng)};  // inside the soup
                r.tmin = -2.0f * u01(rng);
                r.tmax = (rng() % 2) ? infinity : 2.0f * u01(rng);
                c.rays.push_back(r);
            }
            c.rays.push_back({{0, 0, 0}, -1.0f, {-0.0f, 0.0f, -1.0f}, 10.0f});
            out.push_back(std::move(c));
        }
        {
            // Flat (axis-aligned) boxes met at negative t, some exactly at tmin: the slab test's
            // rounding must not cull them (the BVH did, before rays with tmin < 0 took the exact path).
            Case c{"negative_tmin_flat", test::axis_aligned_quads(6), {}};
            std::mt19937 rng(39);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            auto rays = test::axis_parallel_rays(bounds_of(c.triangles), 600, 40);
            auto more = test::random_rays(bounds_of(c.triangles), 400, 41);
            rays.insert(rays.end(), more.begin(), more.end());
            for (Ray r : rays) {
                r.tmin = (rng() % 3 == 0) ? -float(rng() % 4) : -4.0f * u01(rng);
                c.rays.push_back(r);
            }
            c.rays.push_back({{0.5f, 0.5f, 0}, -1.0f, {-0.0f, 0.0f, -1.0f}, 10.0f});
            out.push_back(std::move(c));
        }
        {
            // Direction components so small that 1/d overflows (denormals), mixed with normal
            // ones: hits at t up to 1e21 are still hits (found by fuzz_rays).
            Case c{"tiny_directions", test::axis_aligned_quads(4), {}};
            std::mt19937 rng(42);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            const float tiny[] = {4.59e-41f, -3e-39f, 1e-38f, 0.0f, -0.0f};
            for (int i = 0; i < 600; ++i) {
                Ray r;
                r.org = {0.1f + 3.8f * u01(rng), 0.1f + 3.8f * u01(rng), -0.5f - 1e-19f * float(rng() % 3)};
                const int axis = rng() % 3 == 0 ? int(rng() % 2) : 2;  // mostly towards the z planes
                for (int a = 0; a < 3; ++a) r.dir[a] = a == axis ? (0.1f + u01(rng)) : tiny[rng() % 5];
                if (rng() % 4 == 0) r.dir[axis] = tiny[rng() % 3];  // every component tiny
                c.rays.push_back(r);
            }
            c.rays.push_back({{0, 8.8e-44f, -1.0842103e-19f}, 0.0f, {0, 0, 4.591775e-41f}, 1.7e38f});
            out.push_back(std::move(c));
        }
        {
            // Triangles in planes a few denormals apart (x = k * denorm_min): over so small an
            // extent a builder's bins / extent overflows to +inf, and on x every centroid maps to
            // bin 0 (sbvh's scalar conversion of such a product was undefined), while y has real
            // splits beside x's NaN costs.
            Case c{"denormal_spread", {}, {}};
            for (int i = 0; i < 200; ++i) {
                const float x = float(i % 50) * std::numeric_limits<float>::denorm_min();
                const float y = 0.01f * float(i / 50);
                c.triangles.push_back({{x, y, 0}, {x, y + 1, 0}, {x, y, 1}});
            }
            c.rays = test::random_rays({{-1.0f, -0.5f, -0.5f}, {1.0f, 1.5f, 1.5f}}, 800, 33);
            auto ap = test::axis_parallel_rays(bounds_of(c.triangles), 300, 34);
            c.rays.insert(c.rays.end(), ap.begin(), ap.end());
            out.push_back(std::move(c));
        }
        {
            // A sliver with denormal coordinates, 1e-33 thin in y and 1.3e8 long in x (found by
            // fuzz_ply): the harness's eight rays through the centre of its bounds (with and
            // without the PLY's unused fourth vertex), plus random rays at it.
            const Vec3 p0{4.76837158203125e-07f, 2.3509661407392994e-38f, -4.657254581985626e-10f};
            const Vec3 p1{21648.173828125f, 1.5430185370786298e-33f, 4.591774807899561e-41f};
            const Vec3 p2{-134217728.0f, 2.7550648847397363e-40f, 8.904753485694528e-07f};
            Case c{"denormal_sliver", {Triangle{p0, p1, p2}}, {}};
            BBox with_unused = bounds_of(c.triangles);
            with_unused.extend(Vec3{3.5f, 1.0f, 0.0f});
            for (const BBox& box : {bounds_of(c.triangles), with_unused}) {
                const Vec3 center = (box.lo + box.hi) * 0.5f;
                for (int i = 0; i < 8; ++i) {
                    const Vec3 dir{float((i & 1) ? 1 : -1), float((i & 2) ? 0.5f : -0.7f), float((i & 4) ? 0.3f : -1)};
                    c.rays.push_back({center - dir * 2.0f, 0.0f, dir, infinity});
                }
            }
            auto more = test::random_rays(bounds_of(c.triangles), 200, 43);
            c.rays.insert(c.rays.end(), more.begin(), more.end());
            out.push_back(std::move(c));
        }
        {
            // The same kind of input with normal floats (fuzz_glb's BVH disagreed with brute force
            // on it before hits had to lie in their triangle's box): a triangle 1.6e35 across in x
            // and z but 2.3e-38 thin in y, three times over, beside a 2x2 quad.
            const Triangle sliver{{0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, -1.6224153e+35f}, {-1.62244e+35f, 2.2956712e-38f, 2.2779508e-41f}};
            Case c{"huge_flat_sliver",
                   {Triangle{{0, 5, 0}, {2, 5, 0}, {2, 7, 0}}, Triangle{{0, 5, 0}, {2, 7, 0}, {0, 7, 0}}, sliver, sliver,
                    sliver},
                   {}};
            const BBox box = bounds_of(c.triangles);
            const Vec3 center = (box.lo + box.hi) * 0.5f;
            for (int i = 0; i < 8; ++i) {
                const Vec3 dir{float((i & 1) ? 1 : -1), float((i & 2) ? 0.5f : -0.7f), float((i & 4) ? 0.3f : -1)};
                c.rays.push_back({center - dir * 2.0f, 0.0f, dir, infinity});
            }
            BBox near_quad{{-1, 4, -1}, {3, 8, 2}};
            auto more = test::random_rays(near_quad, 200, 44);
            c.rays.insert(c.rays.end(), more.begin(), more.end());
            out.push_back(std::move(c));
        }
        {
            // Tiny (denormal, FLT_MIN-sized), zero and ordinary direction components of both signs
            // in every mix, origins on or a hair off the quads' planes and on the structures' split
            // planes (integer coordinates), tmin < 0 on a third: the reciprocal of a tiny component
            // overflows, and the hits lie at t up to 1e38, some behind the origin. The component
            // towards the quads' plane is the largest, so the watertight test's t is well
            // conditioned (it is not for rays nearly in the plane, see docs/robustness.md).
            Case c{"tiny_mixed", test::axis_aligned_quads(4), {}};
            c.watertight_only = true;
            std::mt19937 rng(43);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            const float tiny[] = {1.4e-45f, 4.59e-41f, 2.9e-39f, 3e-39f, 1e-38f, 1.1754944e-38f, 0.0f};
            const float off[] = {0.0f, 1e-30f, 1e-19f, 1e-7f, 0.01f};
            const float tmins[] = {-infinity, -3e38f, -1e21f, -1.0f, -0.0f};
            auto sign = [&] { return rng() % 2 ? 1.0f : -1.0f; };
            for (int i = 0; i < 1500; ++i) {
                const int axis = int(rng() % 3);  // towards the z = 0, y = -3 or x = -3 quads
                const float level = axis == 2 ? 0.0f : -3.0f;
                Ray r;
                bool snapped[3];
                for (int a = 0; a < 3; ++a) {
                    r.org[a] = 2.0f * float(rng() % 4) + 1.2f * u01(rng) - 0.1f + (a == 2 && axis == 0 ? 0.5f : 0.0f);
                    snapped[a] = rng() % 4 == 0;
                    if (snapped[a]) r.org[a] = std::round(r.org[a] * 2.0f) * 0.5f;  // on an edge or split plane
                }
                const float side = sign();
                r.org[axis] = level + side * off[rng() % 5];
                const float along = rng() % 2 ? tiny[rng() % 6] : 0.1f + u01(rng);
                for (int a = 0; a < 3; ++a) {
                    // Strictly below `along`. A tiny component off a plane the origin lies on is
                    // left out: the triangle tests' float shear underflows there (see
                    // docs/robustness.md), so they accept hits the exact ray misses.
                    float other = rng() % 3 && !snapped[a] ? tiny[rng() % 7] : 0.5f * along * u01(rng);
                    if (!(other < along) || (snapped[a] && rng() % 2)) other = 0.0f;
                    r.dir[a] = sign() * other;
                }
                r.dir[axis] = -side * along;                      // towards the plane
                if (rng() % 5 == 0) r.dir[axis] = -r.dir[axis];  // away: only a tmin < 0 finds the quad
                if (rng() % 3 == 0) r.tmin = tmins[rng() % 5];
                if (rng() % 7 == 0) r.tmax = r.tmin < 0.0f && rng() % 2 ? 0.0f : 1e30f;
                c.rays.push_back(r);
            }
            out.push_back(std::move(c));
        }
        {
            // tmin < 0 through every structure on a real scan, from inside the bunny (the closest
            // hit is then usually behind the origin) and from its vertices (the triangles of a fan
            // tie at t = 0; the lowest id must win), with tmax below, at and above 0.
            const std::vector<Triangle>& bunny = out[0].triangles;
            Case c{"bunny_negative_tmin", bunny, {}};
            const BBox box = bounds_of(bunny);
            std::mt19937 rng(44);
            std::uniform_real_distribution<float> u01(0.0f, 1.0f);
            const float tmins[] = {-infinity, -1.0f, -0.02f, -0.0f, 0.0f};
            const float tmaxs[] = {infinity, 0.05f, 0.0f, -0.0f, -0.01f};
            std::vector<Ray> rays = test::rays_from_point((box.lo + box.hi) * 0.5f, 300, 45);
            for (int i = 0; i < 300; ++i) {
                const Triangle& t = bunny[rng() % bunny.size()];
                rays.push_back({i % 3 == 0 ? t.p0 : i % 3 == 1 ? t.p1 : t.p2, 0.0f,
                                {2 * u01(rng) - 1, 2 * u01(rng) - 1, 2 * u01(rng) - 1}, infinity});
            }
            for (Ray r : rays) {
                r.tmin = tmins[rng() % 5];
                r.tmax = rng() % 2 ? infinity : tmaxs[rng() % 5];
                c.rays.push_back(r);
            }
            c.real_scan = true;
            out.push_back(std::move(c));
        }
        {
            // tmin < 0 on axis-parallel (+-0.0) and random rays from origins on the quads' planes
            // and split planes, with empty, point ([0, 0], [-1, -1]) and all-negative ranges.
            Case c{"negative_tmin_planes", test::axis_aligned_quads(4), {}};
            std::mt19937 rng(46);
            const float tmins[] = {-infinity, -100.0f, -1.0f, -1e-30f, -0.0f};
            const float tmaxs[] = {infinity, 2.0f, 1e-30f, 0.0f, -0.5f, -1.0f};
            auto rays = test::axis_parallel_rays(bounds_of(c.triangles), 900, 47);
            auto more = test::random_rays(bounds_of(c.triangles), 600, 48);
            rays.insert(rays.end(), more.begin(), more.end());
            for (Ray r : rays) {
                if (rng() % 2 == 0) r.org = {std::round(r.org.x), std::round(r.org.y), std::round(r.org.z)};
                r.tmin = tmins[rng() % 5];
                r.tmax = rng() % 3 ? infinity : tmaxs[rng() % 6];
                if (rng() % 20 == 0) r.tmin = r.tmax = rng() % 2 ? 0.0f : -1.0f;
                c.rays.push_back(r);
            }
            out.push_back(std::move(c));
        }
        if (sanitized_build) {
            for (Case& c : out) {
                if (!c.real_scan) continue;
                std::vector<Ray> kept;
                for (std::size_t i = 0; i < c.rays.size(); i += 3) kept.push_back(c.rays[i]);
                c.rays = std::move(kept);
            }
        }
        return out;
    }();
    return all;
}

namespace {

/// A tmax just below a hit at t (below it also for t <= 0, where t * 0.999 would be above it).
float just_short_of(float t) { return t > 0.0f ? t * 0.999f : t < 0.0f ? t * 1.001f : -1e-30f; }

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
    const Case& c = accel_cases()[case_index];
    BruteForce brute(c.triangles, test);
    Reference ref;
    for (const Ray& r : c.rays) {
        ref.hits.push_back(brute.intersect(r));
        ref.occluded.push_back(brute.occluded(r));
        // A miss keeps its tmax: the same query as above, so one full scan fewer per miss.
        if (!ref.hits.back().is_hit()) {
            ref.occluded_short.push_back(ref.occluded.back());
            continue;
        }
        Ray shorter = r;
        shorter.tmax = just_short_of(ref.hits.back().t);
        ref.occluded_short.push_back(brute.occluded(shorter));
    }
    return cache[key] = std::move(ref);
}

bool same_t(float a, float b) { return std::fabs(a - b) <= 1e-5f * std::max(1.0f, std::fabs(b)); }

}  // namespace

void check_against_brute(const Accel& bvh, std::size_t ci, TriangleTest test) {
    const Case& c = accel_cases()[ci];
    const Reference& ref = reference(ci, test);
    std::size_t mismatches = 0, hits = 0, near_ties = 0;
    for (std::size_t i = 0; i < c.rays.size(); ++i) {
        const Ray& r = c.rays[i];
        const Hit got = bvh.intersect(r);
        const Hit& want = ref.hits[i];
        // Exact agreement: an accelerator visits every cell that could hold a hit at t <= the
        // closest so far (conservative tests) and breaks exact ties by the lowest primitive id,
        // as brute force does, so prim, t, u and v must be bit-identical.
        const bool closest_ok =
            got.prim == want.prim && (!want.is_hit() || (got.t == want.t && got.u == want.u && got.v == want.v));
        if (!closest_ok && got.is_hit() == want.is_hit() && want.is_hit() && same_t(got.t, want.t)) ++near_ties;
        TraversalCounters counters;
        const Hit counted = bvh.intersect_counted(r, counters);
        const bool counted_ok = counted.prim == got.prim && counted.t == got.t;
        const bool occluded_ok = bvh.occluded(r) == bool(ref.occluded[i]);
        Ray shorter = r;
        if (want.is_hit()) shorter.tmax = just_short_of(want.t);
        const bool short_ok = bvh.occluded(shorter) == bool(ref.occluded_short[i]);
        const bool ok = closest_ok && counted_ok && occluded_ok && short_ok;
        if (c.all_must_hit) {
            EXPECT_TRUE(want.is_hit()) << c.name << " ray " << i << ": brute force let a ray through";
            EXPECT_TRUE(got.is_hit()) << c.name << " ray " << i << ": the accelerator let a ray through";
        }
        hits += want.is_hit();
        if (!ok && ++mismatches <= 5) {
            ADD_FAILURE() << c.name << " ray " << i << " org (" << r.org.x << "," << r.org.y << "," << r.org.z
                          << ") dir (" << r.dir.x << "," << r.dir.y << "," << r.dir.z << ") t [" << r.tmin << ", "
                          << r.tmax << "] want prim " << want.prim << " t " << want.t << " got prim " << got.prim
                          << " t " << got.t << (closest_ok ? "" : " [closest]") << (counted_ok ? "" : " [counted]")
                          << (occluded_ok ? "" : " [occluded]") << (short_ok ? "" : " [occluded, shorter tmax]");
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

void check_packets_against_brute(const Accel& accel, std::size_t ci, TriangleTest test, int packet_size) {
    const Case& c = accel_cases()[ci];
    const Reference& ref = reference(ci, test);
    const std::size_t n = c.rays.size();
    if (n == 0) return;
    const Hit sentinel{-1.0f, 0xDEADBEEFu, 2.0f, 3.0f};
    std::size_t mismatches = 0, packets = 0;
    // Two orders: consecutive rays, and a stride coprime to most sizes (mixed directions).
    for (const std::size_t stride : {std::size_t(1), std::size_t(7919)}) {
        for (std::size_t start = 0; start < n; start += std::size_t(packet_size)) {
            const int count = int(std::min<std::size_t>(std::size_t(packet_size), n - start));
            Ray rays[max_packet_rays], shorter[max_packet_rays];
            std::size_t index[max_packet_rays];
            for (int k = 0; k < count; ++k) {
                index[k] = (start + std::size_t(k)) * stride % n;
                rays[k] = shorter[k] = c.rays[index[k]];
                if (ref.hits[index[k]].is_hit()) shorter[k].tmax = just_short_of(ref.hits[index[k]].t);
            }
            const std::uint32_t full = count == 32 ? ~0u : (1u << count) - 1u;
            // A partial mask that changes from packet to packet (never empty).
            std::uint32_t partial = (0x9E3779B9u * std::uint32_t(start / std::size_t(packet_size) + 1)) >> 7 & full;
            if (partial == 0) partial = 1;
            for (const std::uint32_t mask : {full, partial}) {
                ++packets;
                Hit hits[max_packet_rays];
                std::fill(hits, hits + max_packet_rays, sentinel);
                accel.intersect_packet({rays, std::size_t(count)}, mask, {hits, std::size_t(count)});
                const std::uint32_t occ = accel.occluded_packet({rays, std::size_t(count)}, mask);
                const std::uint32_t occ_short = accel.occluded_packet({shorter, std::size_t(count)}, mask);
                for (int k = 0; k < count; ++k) {
                    const bool on = (mask >> k & 1u) != 0;
                    const Hit& want = on ? ref.hits[index[k]] : sentinel;
                    const Hit& got = hits[k];
                    bool ok = std::memcmp(&got, &want, sizeof(Hit)) == 0;
                    ok = ok && bool(occ >> k & 1u) == (on && ref.occluded[index[k]]);
                    ok = ok && bool(occ_short >> k & 1u) == (on && ref.occluded_short[index[k]]);
                    if (!ok && ++mismatches <= 5) {
                        const Ray& r = rays[k];
                        ADD_FAILURE() << c.name << " packet of " << count << " at " << start << " stride " << stride
                                      << " lane " << k << (on ? " (on)" : " (off)") << " ray " << index[k] << " org ("
                                      << r.org.x << "," << r.org.y << "," << r.org.z << ") dir (" << r.dir.x << ","
                                      << r.dir.y << "," << r.dir.z << ") want prim " << want.prim << " t " << want.t
                                      << " got prim " << got.prim << " t " << got.t << " occluded "
                                      << (occ >> k & 1u) << "/" << int(ref.occluded[index[k]]) << " short "
                                      << (occ_short >> k & 1u) << "/" << int(ref.occluded_short[index[k]]);
                    }
                }
            }
        }
    }
    EXPECT_EQ(mismatches, 0u) << c.name << ": " << mismatches << " lanes differ in " << packets << " packets of "
                              << packet_size;
}

}  // namespace boxwood::test
