// `--accel grid` and `--accel octree` through the CLI: stats (JSON contract plus the reference
// and resolution fields), raycast bit-identical to brute force on the bunny, render and bench
// accept them, and their options are validated (exit 2 naming the option).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace boxwood::test {
namespace {

std::string bunny() { return quoted(scene_path("stanford_bunny.obj")); }

nlohmann::json stats_json(const std::string& args) {
    const CliResult r = run_cli("stats " + args + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    nlohmann::json j;
    EXPECT_NO_THROW(j = nlohmann::json::parse(r.out)) << "stdout:\n" << r.out;
    return j;
}

TEST(CliSpace, StatsJsonForGridAndOctree) {
    for (const char* accel : {"grid", "octree"}) {
        const nlohmann::json j = stats_json(bunny() + " --accel " + accel);
        for (const char* key : {"triangles", "build_ms", "sah_cost", "nodes", "leaves", "max_depth", "bytes",
                                "references", "reference_cap", "empty_leaves"})
            EXPECT_TRUE(j.contains(key) && j.at(key).is_number()) << accel << " " << key;
        EXPECT_EQ(j.at("accel"), accel);
        EXPECT_EQ(j.at("builder"), "");  // no builders
        EXPECT_EQ(j.at("triangles"), 69451);
        EXPECT_GE(j.at("references").get<double>(), 69451.0);
        EXPECT_LE(j.at("references").get<double>(), j.at("reference_cap").get<double>());
        EXPECT_GT(j.at("sah_cost").get<double>(), 1.0);
        EXPECT_FALSE(j.at("capped").get<bool>()) << accel;
    }
    const nlohmann::json g = stats_json(bunny() + " --accel grid --grid-lambda 1");
    ASSERT_TRUE(g.contains("resolution"));
    const double cells = g["resolution"][0].get<double>() * g["resolution"][1].get<double>() * g["resolution"][2].get<double>();
    EXPECT_LE(cells, 69451.0);
    EXPECT_EQ(g.at("nodes").get<double>(), cells + 1);
    const nlohmann::json o = stats_json(bunny() + " --accel octree --octree-max-depth 3");
    EXPECT_LE(o.at("max_depth").get<int>(), 3);
    EXPECT_TRUE(o.at("capped").get<bool>());
    // The readable table names the references.
    const CliResult table = run_cli("stats " + bunny() + " --accel grid -q");
    ASSERT_EQ(table.status, 0) << table.err;
    EXPECT_NE(table.out.find("references"), std::string::npos);
    EXPECT_NE(table.out.find("resolution"), std::string::npos);
}

TEST(CliSpace, RaycastAgreesWithBruteForce) {
    const std::string dir = temp_dir("cli_space");
    // A quarter of the rays under sanitizers, where brute force on the bunny is slow.
    const int w = sanitized_build ? 24 : 48, h = sanitized_build ? 18 : 36;
    std::vector<Ray> rays = camera_rays({-0.0169f, 0.13f, 0.26f}, {-0.0169f, 0.105f, -0.0016f}, {0, 1, 0}, 40.0f, w, h);
    write_rays_file(dir + "/in.rays", rays);
    const CliResult ref = run_cli("raycast " + bunny() + " --rays " + quoted(dir + "/in.rays") + " --out " +
                                  quoted(dir + "/brute.hits") + " --accel brute -q");
    ASSERT_EQ(ref.status, 0) << ref.err;
    const std::string want = read_bytes(dir + "/brute.hits");
    ASSERT_EQ(want.size(), rays.size() * 16);
    for (const char* accel : {"grid", "octree"}) {
        const std::string out = dir + "/" + accel + ".hits";
        const CliResult r = run_cli("raycast " + bunny() + " --rays " + quoted(dir + "/in.rays") + " --out " +
                                    quoted(out) + " --accel " + accel + " -q");
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_EQ(read_bytes(out), want) << accel << ": .hits differ from brute force";
    }
}

TEST(CliSpace, RenderAndBenchAcceptThem) {
    const std::string dir = temp_dir("cli_space_render");
    for (const char* accel : {"grid", "octree"}) {
        const CliResult r = run_cli("render -o " + quoted(dir + "/" + accel + ".png") +
                                    " --width 32 --height 24 --spp 1 --integrator normals --quiet --accel " + accel);
        EXPECT_EQ(r.status, 0) << accel << "\n" << r.err;
        EXPECT_TRUE(file_exists(dir + "/" + accel + ".png"));
    }
    const CliResult b = run_cli("bench " + quoted(scene_path("suzanne.obj")) +
                                " --accel grid,octree --width 32 --height 24 --reps 1 --warmup 0 --threads 1 --json -q");
    ASSERT_EQ(b.status, 0) << b.err;
    const nlohmann::json j = nlohmann::json::parse(b.out);
    int rows = 0;
    for (const auto& row : j["results"]) {
        if (row["accel"] != "grid" && row["accel"] != "octree") continue;
        ++rows;
        EXPECT_GT(row["mrays_per_s"]["primary"].get<double>(), 0.0);
        EXPECT_GE(row["build_ms"].get<double>(), 0.0);
    }
    EXPECT_EQ(rows, 2);
}

TEST(CliSpace, BadOptionsAreUsageErrors) {
    for (const std::string bad : {"--grid-lambda 0", "--grid-lambda x", "--grid-max-resolution 0",
                                  "--max-references 0", "--octree-leaf-size 0", "--octree-max-depth 40"}) {
        const CliResult r = run_cli("stats --accel grid " + bad);
        EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
        EXPECT_TRUE(is_one_line(r.err)) << r.err;
        EXPECT_NE(r.err.find(bad.substr(0, bad.find(' '))), std::string::npos) << r.err;
    }
    // A BVH builder name is not checked for other structures, but still for the BVH.
    EXPECT_EQ(run_cli("stats --accel octree --builder nope --json").status, 0);
    EXPECT_EQ(run_cli("stats --accel bvh --builder nope --json").status, 2);
}

}  // namespace
}  // namespace boxwood::test
