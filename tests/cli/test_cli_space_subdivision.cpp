// `--accel kdtree` and `--accel bih` through the CLI: stats (the JSON contract plus the
// reference and depth-cap fields), raycast byte-identical to brute force, and option errors.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace boxwood::test {
namespace {

nlohmann::json stats_json(const std::string& args) {
    const CliResult r = run_cli("stats " + args + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    nlohmann::json j;
    EXPECT_NO_THROW(j = nlohmann::json::parse(r.out)) << "stdout:\n" << r.out;
    return j;
}

TEST(CliSpaceSubdivision, StatsJson) {
    for (const char* accel : {"kdtree", "bih"}) {
        SCOPED_TRACE(accel);
        const nlohmann::json j = stats_json(std::string("--accel ") + accel);
        for (const char* key : {"triangles", "build_ms", "sah_cost", "nodes", "leaves", "max_depth", "bytes",
                                "references", "depth_limit", "depth_limit_leaves"})
            EXPECT_TRUE(j.contains(key) && j.at(key).is_number()) << key << " in " << j.dump();
        EXPECT_EQ(j.at("accel"), accel);
        EXPECT_EQ(j.at("builder"), "");
        EXPECT_EQ(j.at("nodes").get<long>(), 2 * j.at("leaves").get<long>() - 1);
        EXPECT_LE(j.at("max_depth").get<long>(), j.at("depth_limit").get<long>());
        EXPECT_GE(j.at("references").get<long>(), j.at("triangles").get<long>());
        EXPECT_GT(j.at("sah_cost").get<double>(), 0.0);
        EXPECT_LT(j.at("sah_cost").get<double>(), j.at("triangles").get<double>() / 10);
    }
    // The kD-tree's caps are reported and honoured.
    const nlohmann::json capped = stats_json("--accel kdtree --kd-max-depth 5 --kd-max-refs 1.5");
    EXPECT_EQ(capped.at("depth_limit"), 5);
    EXPECT_LE(capped.at("max_depth").get<long>(), 5);
    EXPECT_LE(capped.at("references").get<double>(), 1.5 * capped.at("triangles").get<double>());
}

TEST(CliSpaceSubdivision, StatsTable) {
    const CliResult r = run_cli("stats --accel kdtree --quiet");
    EXPECT_EQ(r.status, 0) << r.err;
    for (const char* row : {"kdtree", "SAH cost", "references", "depth limit", "reference limit"})
        EXPECT_NE(r.out.find(row), std::string::npos) << row << " in\n" << r.out;
}

TEST(CliSpaceSubdivision, RaycastMatchesBruteForce) {
    const std::string dir = temp_dir("cli_space_subdivision");
    const std::string rays = dir + "/bunny.rays";
    // A quarter of the rays under sanitizers, where brute force on the bunny is slow.
    const int w = sanitized_build ? 24 : 48, h = sanitized_build ? 16 : 32;
    write_rays_file(rays, camera_rays({-0.0169f, 0.13f, 0.26f}, {-0.0169f, 0.105f, -0.0016f}, {0.0f, 1.0f, 0.0f},
                                      40.0f, w, h));
    const std::string bunny = quoted(scene_path("stanford_bunny.obj"));
    auto run = [&](const std::string& accel, const std::string& out, const std::string& extra) {
        const CliResult r = run_cli("raycast " + bunny + " --rays " + quoted(rays) + " --out " + quoted(out) +
                                    " --accel " + accel + " --quiet " + extra);
        EXPECT_EQ(r.status, 0) << accel << "\n" << r.err;
        return read_bytes(out);
    };
    const std::string brute_hits = run("brute", dir + "/brute.hits", "");
    const std::string brute_occ = run("brute", dir + "/brute.occ", "--any-hit");
    ASSERT_EQ(brute_hits.size(), std::size_t(w) * std::size_t(h) * 16u);
    for (const char* accel : {"kdtree", "bih"}) {
        SCOPED_TRACE(accel);
        EXPECT_EQ(run(accel, dir + "/" + accel + ".hits", ""), brute_hits);
        EXPECT_EQ(run(accel, dir + "/" + accel + ".occ", "--any-hit"), brute_occ);
    }
}

TEST(CliSpaceSubdivision, BadOptionsExitTwo) {
    for (const char* args : {"--accel kdtree --kd-max-depth 65", "--accel kdtree --kd-max-refs 0.5",
                             "--accel kdtree --kd-empty-bonus 1", "--accel kdtre"}) {
        const CliResult r = run_cli(std::string("stats ") + args);
        EXPECT_EQ(r.status, 2) << args;
        EXPECT_TRUE(is_one_line(r.err)) << args << ": " << r.err;
    }
    const CliResult r = run_cli("stats --kd-max-depth 70");
    EXPECT_NE(r.err.find("--kd-max-depth"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace boxwood::test
