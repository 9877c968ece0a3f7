// Packet traversal (intersect_packet / occluded_packet) of the wide BVH, 8 and 16 lanes, on
// every ISA this CPU has plus the scalar twin, widths 4 and 8, both triangle tests, against
// brute force lane by lane on every accel case (full and partial masks, coherent and mixed
// packets), and on real scenes' camera rays in 4x4 / 4x2 pixel tiles. The generic fallback
// (other structures and the binary BVH) is checked the same way.
#include <gtest/gtest.h>

#include <cstring>
#include <tuple>
#include <vector>

#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/bvh/wide_bvh.h"
#include "boxwood/io/camera_list.h"
#include "boxwood/io/import.h"
#include "accel_cases.h"
#include "synthetic.h"
#include "test_support.h"

namespace boxwood {
namespace {

const std::vector<test::AccelCase>& cases() { return test::accel_cases(); }

using Config = std::tuple<int, SimdIsa, int, TriangleTest>;  // BVH width, ISA, packet size, test

/// Cases the Moller-Trumbore runs skip, as the wide suite does: those that need a watertight
/// test (closed meshes hit at edges and vertices), and the bunny, whose Moller-Trumbore
/// reference costs ~15 s (Moller-Trumbore packets see the bunny in CameraTilesAgree).
bool skip_for(TriangleTest test, const test::AccelCase& c) {
    return test == TriangleTest::moller_trumbore && (c.all_must_hit || c.watertight_only || c.name == "bunny");
}

/// Full 8 and 16 lanes and partial 5 and 13 (the 8- and 16-lane kernels with idle lanes). Under
/// sanitizers 16 and 5 only: both kernels still run on every ISA and width.
std::vector<int> packet_sizes() {
    if (test::sanitized_build) return {16, 5};
    return {8, 16, 5, 13};
}
class PacketVsBrute : public ::testing::TestWithParam<Config> {};

TEST_P(PacketVsBrute, AgreesLaneByLane) {
    auto [width, isa, packet, triangle_test] = GetParam();
    if (!simd_isa_supported(isa)) GTEST_SKIP() << "this CPU lacks " << to_string(isa);
    if (test::sanitized_build && isa == SimdIsa::scalar && packet != 5)
        GTEST_SKIP() << "under sanitizers the scalar twin runs 5-lane packets only (its template is the same for 16)";
    if (triangle_test == TriangleTest::moller_trumbore && packet == 13)
        GTEST_SKIP() << "Moller-Trumbore runs 16-, 8- and 5-lane packets (the traversal code is shared with watertight)";
    // Leaves of one triangle (more nodes per lane) for the full sizes; partial sizes with 4.
    const std::vector<int> leaf_sizes = packet == 8 || packet == 16 ? std::vector<int>{1, 4} : std::vector<int>{4};
    for (int leaf_size : leaf_sizes) {
        BuildOptions options;
        options.width = width;
        options.isa = isa;
        options.leaf_size = leaf_size;
        options.triangle_test = triangle_test;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            if (skip_for(triangle_test, cases()[ci])) continue;
            // The scalar twin's lane loops are 25-100x slower under ASan: there it runs the
            // synthetic cases only (the normal build runs it on the real scans too).
            if (test::sanitized_build && isa == SimdIsa::scalar && cases()[ci].real_scan) continue;
            SCOPED_TRACE(cases()[ci].name + " leaf_size " + std::to_string(leaf_size));
            const std::unique_ptr<Accel> accel = build_accel(cases()[ci].triangles, options);
            // A WideBvh always answers packets with its ISA's packet kernels (the constructor
            // checks they are set; it has no generic-loop fallback).
            ASSERT_NE(dynamic_cast<const WideBvh*>(accel.get()), nullptr);
            test::check_packets_against_brute(*accel, ci, options.triangle_test, packet);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, PacketVsBrute,
                         ::testing::Combine(::testing::Values(4, 8),
                                            ::testing::Values(SimdIsa::scalar, SimdIsa::avx2, SimdIsa::avx512),
                                            ::testing::ValuesIn(packet_sizes()),
                                            ::testing::Values(TriangleTest::watertight, TriangleTest::moller_trumbore)),
                         [](const auto& info) {
                             return "w" + std::to_string(std::get<0>(info.param)) + "_" +
                                    to_string(std::get<1>(info.param)) + "_p" + std::to_string(std::get<2>(info.param)) +
                                    (std::get<3>(info.param) == TriangleTest::watertight ? "_wt" : "_mt");
                         });

/// The generic loop (Accel's default) for structures without packet kernels.
TEST(PacketFallback, OtherStructures) {
    // One loop serves every structure; under sanitizers two of them (the kD-tree build is slow there).
    const std::vector<const char*> structures = test::sanitized_build ? std::vector<const char*>{"bvh", "grid"}
                                                                      : std::vector<const char*>{"bvh", "kdtree", "grid"};
    for (const char* accel_name : structures) {
        BuildOptions options;
        options.accel = accel_name;
        if (std::string(accel_name) == "bvh") options.width = 2;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            SCOPED_TRACE(cases()[ci].name + " " + accel_name);
            const auto accel = build_accel(cases()[ci].triangles, options);
            test::check_packets_against_brute(*accel, ci, options.triangle_test, 16);
        }
    }
    BuildOptions mt;  // the binary BVH with Moller-Trumbore
    mt.width = 2;
    mt.triangle_test = TriangleTest::moller_trumbore;
    for (std::size_t ci = 0; ci < cases().size(); ++ci) {
        if (skip_for(mt.triangle_test, cases()[ci])) continue;
        SCOPED_TRACE(cases()[ci].name + " moller-trumbore");
        const auto accel = build_accel(cases()[ci].triangles, mt);
        test::check_packets_against_brute(*accel, ci, mt.triangle_test, 16);
    }
}

/// Primary rays of real scenes (their cameras.json views), traced as tiles the way the bench and
/// the renderer group them: every lane against the single-ray kernel (itself checked against
/// brute force above) and a spaced sample of lanes against brute force, bit for bit.
TEST(PacketRealScenes, CameraTilesAgree) {
    // Under sanitizers suzanne only: brute force on the big scenes is slow there.
    const std::vector<const char*> names = test::sanitized_build
                                               ? std::vector<const char*>{"suzanne.obj"}
                                               : std::vector<const char*>{"suzanne.obj", "stanford_bunny.obj", "sibenik.obj"};
    for (const char* name : names) {
        SCOPED_TRACE(name);
        const std::string path = test::scene_path(name);
        const Scene scene = load_scene(path);
        const auto listed = find_listed_camera(path);
        ASSERT_TRUE(listed.has_value());
        const Camera& cam = listed->camera;
        const int w = 96, h = 72;
        const std::vector<Ray> rays = test::camera_rays(cam.eye, cam.target, cam.up, cam.fov_deg, w, h);
        for (TriangleTest triangle_test : {TriangleTest::watertight, TriangleTest::moller_trumbore})
        for (SimdIsa isa : {SimdIsa::scalar, SimdIsa::avx2, SimdIsa::avx512}) {
            if (!simd_isa_supported(isa)) continue;
            const BruteForce brute(scene.triangles(), triangle_test);
            BuildOptions options;
            options.isa = isa;
            options.triangle_test = triangle_test;
            const auto accel = build_accel(scene.triangles(), options);
            for (int tile_h : {4, 2}) {  // 4x4 tiles (16 lanes), 4x2 tiles (8 lanes)
                std::size_t wrong = 0, hits = 0, checked = 0;
                for (int ty = 0; ty < h; ty += tile_h)
                    for (int tx = 0; tx < w; tx += 4) {
                        Ray tile[16];
                        int idx[16];
                        int n = 0;
                        for (int dy = 0; dy < tile_h; ++dy)
                            for (int dx = 0; dx < 4; ++dx) {
                                idx[n] = (ty + dy) * w + tx + dx;
                                tile[n] = rays[std::size_t(idx[n])];
                                ++n;
                            }
                        Hit got[16];
                        accel->intersect_packet({tile, std::size_t(n)}, (1u << n) - 1u, {got, std::size_t(n)});
                        const std::uint32_t occ = accel->occluded_packet({tile, std::size_t(n)}, (1u << n) - 1u);
                        for (int k = 0; k < n; ++k) {
                            Hit want = accel->intersect(tile[k]);
                            bool want_occ = accel->occluded(tile[k]);
                            if (idx[k] % 37 == 0) {  // and brute force on a sample
                                want = brute.intersect(tile[k]);
                                want_occ = brute.occluded(tile[k]);
                                ++checked;
                            }
                            hits += want.is_hit();
                            if (std::memcmp(&got[k], &want, sizeof(Hit)) != 0 || bool(occ >> k & 1u) != want_occ) {
                                if (++wrong <= 3)
                                    ADD_FAILURE() << to_string(isa) << " " << to_string(triangle_test) << " tile " << tx << "," << ty << " lane " << k
                                                  << " want prim " << want.prim << " got " << got[k].prim;
                            }
                        }
                    }
                EXPECT_EQ(wrong, 0u) << to_string(isa) << " tiles of " << 4 * tile_h;
                EXPECT_GT(hits, std::size_t(w * h / 10)) << "the view should hit the scene";
                EXPECT_GT(checked, 100u);
            }
        }
    }
}

}  // namespace
}  // namespace boxwood
