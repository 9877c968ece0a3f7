// `boxwood raycast` end to end on the bunny: brute force and BVH agree ray by ray, any-hit
// output agrees with the closest hits, and bad ray files fail cleanly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cli_support.h"

namespace boxwood::test {
namespace {

// A quarter of the rays under sanitizers: brute force on the bunny is the slow part there.
constexpr int width = test::sanitized_build ? 32 : 64, height = test::sanitized_build ? 24 : 48;

/// The bunny's camera from ../shared/scenes/cameras.json.
std::vector<Ray> bunny_rays() {
    return camera_rays({-0.0169f, 0.13f, 0.26f}, {-0.0169f, 0.105f, -0.0016f}, {0.0f, 1.0f, 0.0f}, 40.0f,
                       width, height);
}

std::string bunny() { return quoted(scene_path("stanford_bunny.obj")); }

/// Runs raycast and returns the hits it wrote.
std::vector<Hit> raycast_hits(const std::string& rays, const std::string& out, const std::string& extra) {
    const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays) + " --out " + quoted(out) + " " + extra);
    EXPECT_EQ(r.status, 0) << extra << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << "raycast writes nothing on stdout\n" << r.out;
    return read_hits_file(out);
}

std::string raycast_occlusion(const std::string& rays, const std::string& out, const std::string& extra) {
    const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays) + " --out " + quoted(out) +
                                " --any-hit " + extra);
    EXPECT_EQ(r.status, 0) << extra << "\n" << r.err;
    return read_bytes(out);
}

/// Bit-identical records: every accelerator returns exactly brute force's answer (ties go to the
/// lowest primitive id), so the .hits files must match byte for byte.
void expect_same_hits(const std::vector<Hit>& expected, const std::vector<Hit>& actual, const std::string& what) {
    ASSERT_EQ(expected.size(), actual.size()) << what;
    std::size_t differing = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
        const Hit& e = expected[i];
        const Hit& a = actual[i];
        const bool same = e.prim == a.prim && (e.t == a.t || (std::isinf(e.t) && std::isinf(a.t))) &&
                          (!e.is_hit() || (e.u == a.u && e.v == a.v));
        if (!same && ++differing <= 3)
            ADD_FAILURE() << what << ": ray " << i << " expected prim " << e.prim << " t " << e.t << ", got prim "
                          << a.prim << " t " << a.t;
    }
    EXPECT_EQ(differing, 0u) << what;
}

class CliRaycast : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new std::string(temp_dir("cli_raycast"));
        write_rays_file(rays_path(), bunny_rays());
        const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays_path()) + " --out " +
                                    quoted(*dir_ + "/brute.hits") + " --accel brute");
        ASSERT_EQ(r.status, 0) << r.err;
        reference_ = new std::vector<Hit>(read_hits_file(*dir_ + "/brute.hits"));
    }
    static void TearDownTestSuite() {
        delete dir_;
        delete reference_;
    }
    static std::string rays_path() { return *dir_ + "/bunny.rays"; }
    static std::string path(const std::string& name) { return *dir_ + "/" + name; }

    static std::string* dir_;
    static std::vector<Hit>* reference_;
};
std::string* CliRaycast::dir_ = nullptr;
std::vector<Hit>* CliRaycast::reference_ = nullptr;

TEST_F(CliRaycast, BruteForceHitsAFairShare) {
    ASSERT_EQ(reference_->size(), std::size_t(width * height));
    std::size_t hits = 0;
    for (const Hit& h : *reference_) {
        if (!h.is_hit()) {
            EXPECT_EQ(h.prim, invalid_prim);
            continue;
        }
        ++hits;
        EXPECT_LT(h.prim, 69451u);
        EXPECT_GT(h.t, 0.0f);
        EXPECT_GE(h.u, 0.0f);
        EXPECT_GE(h.v, 0.0f);
        EXPECT_LE(h.u + h.v, 1.0f + 1e-6f);
    }
    // The camera frames the bunny: a good part of the image, but not all of it, is bunny.
    EXPECT_GT(hits, reference_->size() / 5);
    EXPECT_LT(hits, reference_->size());
}

TEST_F(CliRaycast, BvhAgreesWithBruteForce) {
    expect_same_hits(*reference_, raycast_hits(rays_path(), path("bvh.hits"), "--accel bvh"), "bvh");
}

TEST_F(CliRaycast, EveryBuilderAndOrderAgreesWithBruteForce) {
    for (const std::string builder : {"median-alternate", "median-longest", "sweep-sah", "binned-sah", "sbvh"})
        for (const std::string order : {"distance", "split-axis-sign", "centroid-axis"}) {
            // Under sanitizers every builder once and every order once (7 runs, not 15): each
            // run loads and builds the bunny there. The property suites check every pair on
            // the synthetic cases, and sbvh on the bunny in one order.
            if (test::sanitized_build && order != "distance" && builder != "binned-sah") continue;
            const std::string extra = "--quiet --builder " + builder + " --order " + order;
            expect_same_hits(*reference_, raycast_hits(rays_path(), path("variant.hits"), extra), extra);
        }
    expect_same_hits(*reference_, raycast_hits(rays_path(), path("recursive.hits"), "--quiet --kernel recursive"),
                     "recursive kernel");
}

TEST_F(CliRaycast, ThreadCountDoesNotChangeTheOutput) {
    raycast_hits(rays_path(), path("one.hits"), "--quiet --threads 1");
    raycast_hits(rays_path(), path("two.hits"), "--quiet --threads 2");
    EXPECT_EQ(read_bytes(path("one.hits")), read_bytes(path("two.hits")));
}

TEST_F(CliRaycast, PacketsForCoherentRunsGiveTheSameBytes) {
    // The camera rays share their origin: every run of 16 goes down as a packet by default.
    const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays_path()) + " --out " +
                                quoted(path("packets.hits")) + " --threads 1");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find(std::to_string(width * height) + " in packets"), std::string::npos) << r.err;
    const CliResult alone = run_cli("raycast " + bunny() + " --rays " + quoted(rays_path()) + " --out " +
                                    quoted(path("alone.hits")) + " --threads 1 --no-packets");
    ASSERT_EQ(alone.status, 0) << alone.err;
    EXPECT_NE(alone.err.find(", 0 in packets"), std::string::npos) << alone.err;
    EXPECT_EQ(read_bytes(path("packets.hits")), read_bytes(path("alone.hits")));
    expect_same_hits(*reference_, read_hits_file(path("packets.hits")), "packets");
    EXPECT_EQ(raycast_occlusion(rays_path(), path("packets.occ"), "--quiet"),
              raycast_occlusion(rays_path(), path("alone.occ"), "--quiet --no-packets"));
    // Rays from scattered origins are not coherent: none in packets, same answers.
    std::vector<Ray> scattered = bunny_rays();
    for (std::size_t i = 0; i < scattered.size(); ++i) scattered[i].org.x += 1e-4f * float(i % 7);
    write_rays_file(path("scattered.rays"), scattered);
    const CliResult s = run_cli("raycast " + bunny() + " --rays " + quoted(path("scattered.rays")) + " --out " +
                                quoted(path("scattered.hits")));
    ASSERT_EQ(s.status, 0) << s.err;
    EXPECT_NE(s.err.find(", 0 in packets"), std::string::npos) << s.err;
}

TEST_F(CliRaycast, AnyHitAgreesWithClosestHit) {
    for (const char* accel : {"bvh", "brute"}) {
        const std::string occ = raycast_occlusion(rays_path(), path("all.occ"), std::string("--accel ") + accel);
        ASSERT_EQ(occ.size(), reference_->size()) << accel;
        for (std::size_t i = 0; i < occ.size(); ++i)
            ASSERT_EQ(occ[i], (*reference_)[i].is_hit() ? 1 : 0) << accel << ": ray " << i;
    }
}

TEST_F(CliRaycast, AnyHitRespectsTmax) {
    // Stop each hitting ray halfway to its closest hit: nothing can be in the way. Extend it
    // a little past the hit: it must be occluded.
    std::vector<Ray> rays = bunny_rays(), short_rays, long_rays;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        if (!(*reference_)[i].is_hit()) continue;
        Ray r = rays[i];
        r.tmax = 0.5f * (*reference_)[i].t;
        short_rays.push_back(r);
        r.tmax = 1.01f * (*reference_)[i].t;
        long_rays.push_back(r);
    }
    write_rays_file(path("short.rays"), short_rays);
    write_rays_file(path("long.rays"), long_rays);
    const std::string short_occ = raycast_occlusion(path("short.rays"), path("short.occ"), "--quiet");
    const std::string long_occ = raycast_occlusion(path("long.rays"), path("long.occ"), "--quiet");
    EXPECT_EQ(short_occ, std::string(short_rays.size(), '\0'));
    EXPECT_EQ(long_occ, std::string(long_rays.size(), '\1'));
}

TEST_F(CliRaycast, QuietMeansNoLog) {
    const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays_path()) + " --out " +
                                quoted(path("quiet.hits")) + " --quiet");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(CliRaycast, EmptyRayFileGivesEmptyOutput) {
    write_file(path("empty.rays"), "");
    EXPECT_TRUE(raycast_hits(path("empty.rays"), path("empty.hits"), "--quiet").empty());
    EXPECT_TRUE(file_exists(path("empty.hits")));
}

TEST_F(CliRaycast, RayFileSizeNotAMultipleOf32) {
    const std::string rays = path("ragged.rays");
    write_file(rays, read_bytes(rays_path()).substr(0, 32 * 10 + 7));
    const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays) + " --out " +
                                quoted(path("ragged.hits")));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << "[" << r.err << "]";
    EXPECT_NE(r.err.find("ragged.rays"), std::string::npos) << r.err;
    EXPECT_FALSE(file_exists(path("ragged.hits"))) << "no output on failure";
}

TEST_F(CliRaycast, MissingRayFile) {
    const std::string rays = path("absent.rays");
    const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays) + " --out " +
                                quoted(path("absent.hits")));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << "[" << r.err << "]";
    EXPECT_NE(r.err.find(rays), std::string::npos) << r.err;
}

TEST_F(CliRaycast, UnwritableOutput) {
    const std::string out = path("no_such_folder/out.hits");
    const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(rays_path()) + " --out " + quoted(out));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << "[" << r.err << "]";
    EXPECT_NE(r.err.find("out.hits"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace boxwood::test
