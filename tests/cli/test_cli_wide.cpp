// The wide BVH on the command line: --bvh-width and --isa in stats, raycast and bench; every
// width and ISA this CPU has writes byte-identical hits; bad values exit 2 naming the option.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "boxwood/accel/accel.h"
#include "boxwood/io/import.h"
#include "cli_support.h"

namespace boxwood::test {
namespace {

std::string bunny() { return quoted(scene_path("stanford_bunny.obj")); }

nlohmann::json json_of(const std::string& args) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    nlohmann::json j;
    EXPECT_NO_THROW(j = nlohmann::json::parse(r.out)) << "stdout:\n" << r.out;
    return j;
}

std::vector<SimdIsa> isas_here() {
    std::vector<SimdIsa> out;
    for (SimdIsa isa : {SimdIsa::scalar, SimdIsa::avx2, SimdIsa::avx512})
        if (simd_isa_supported(isa)) out.push_back(isa);
    return out;
}

TEST(CliWide, StatsReportWidthAndIsa) {
    const nlohmann::json def = json_of("stats --json");
    EXPECT_EQ(def.at("width"), 8);
    EXPECT_EQ(def.at("isa"), to_string(resolve_simd_isa(SimdIsa::auto_)));
    const nlohmann::json two = json_of("stats --bvh-width 2 --json");
    EXPECT_EQ(two.at("width"), 2);
    EXPECT_EQ(two.at("isa"), "scalar");
    // No more leaves (the collapse may merge small subtrees into one), fewer inner nodes, lower
    // SAH cost (DESIGN.md s.3) once collapsed.
    EXPECT_LE(def.at("leaves").get<long>(), two.at("leaves").get<long>());
    EXPECT_LT(def.at("nodes").get<long>(), two.at("nodes").get<long>());
    EXPECT_LT(def.at("sah_cost").get<double>(), two.at("sah_cost").get<double>());
    EXPECT_LT(def.at("max_depth").get<long>(), two.at("max_depth").get<long>());
    const nlohmann::json recursive = json_of("stats --kernel recursive --json");
    EXPECT_EQ(recursive.at("width"), 2) << "auto width: the recursive kernel is binary only";
    for (SimdIsa isa : isas_here()) {
        const nlohmann::json j = json_of("stats --bvh-width 4 --isa " + to_string(isa) + " --json");
        EXPECT_EQ(j.at("width"), 4);
        EXPECT_EQ(j.at("isa"), to_string(isa));
    }
}

TEST(CliWide, BadValuesExitTwoNamingTheOption) {
    struct Case {
        std::string args, option;
        bool bench;  ///< bench has no --kernel or --order
    };
    for (const Case& c : std::vector<Case>{{"--bvh-width 3", "--bvh-width", true},
                                           {"--bvh-width 16", "--bvh-width", true},
                                           {"--bvh-width 8 --kernel recursive", "--bvh-width", false},
                                           {"--bvh-width 4 --order centroid-axis", "--bvh-width", false},
                                           {"--isa sse9", "--isa", true}}) {
        for (const std::string& cmd : std::vector<std::string>{"stats", "bench", "raycast " + bunny() + " --rays none.rays --out none.hits"}) {
            if (cmd == "bench" && !c.bench) continue;
            const CliResult r = run_cli(cmd + " " + c.args);
            EXPECT_EQ(r.status, 2) << cmd << " " << c.args << "\n" << r.err;
            EXPECT_TRUE(is_one_line(r.err)) << r.err;
            EXPECT_NE(r.err.find(c.option), std::string::npos) << r.err;
        }
    }
    if (!simd_isa_supported(SimdIsa::avx512)) {
        const CliResult r = run_cli("stats --isa avx512");
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_NE(r.err.find("--isa"), std::string::npos) << r.err;
    }
}

TEST(CliWide, RaycastIsByteIdenticalOnEveryWidthAndIsa) {
    const std::string dir = temp_dir("cli_wide");
    const std::string rays = dir + "/bunny.rays";
    // Suzanne (small, so the 14 builds stay quick): rays through its box from outside and inside.
    const Scene scene = load_scene(scene_path("suzanne.obj"));
    write_rays_file(rays, random_rays(bounds_of(scene.triangles()), 1536, 41));
    auto raycast = [&](const std::string& extra, const std::string& out) {
        const CliResult r = run_cli("raycast " + quoted(scene_path("suzanne.obj")) + " --rays " + quoted(rays) + " --out " + quoted(out) + " " + extra);
        EXPECT_EQ(r.status, 0) << extra << "\n" << r.err;
        return read_bytes(out);
    };
    const std::string brute = raycast("--accel brute", dir + "/brute.hits");
    const std::string brute_occ = raycast("--accel brute --any-hit", dir + "/brute.occ");
    ASSERT_EQ(brute.size(), 1536u * 16u);
    std::size_t hits = 0;
    for (const Hit& h : read_hits_file(dir + "/brute.hits")) hits += h.is_hit();
    EXPECT_GT(hits, 100u);
    for (int width : {2, 4, 8}) {
        for (SimdIsa isa : isas_here()) {
            if (width == 2 && isa != SimdIsa::scalar) continue;
            const std::string opts = "--bvh-width " + std::to_string(width) + " --isa " + to_string(isa);
            EXPECT_EQ(raycast(opts, dir + "/wide.hits"), brute) << opts;
            EXPECT_EQ(raycast(opts + " --any-hit", dir + "/wide.occ"), brute_occ) << opts;
        }
    }
}

TEST(CliWide, BenchRowsNameWidthAndIsa) {
    const nlohmann::json j = json_of("bench " + quoted(scene_path("suzanne.obj")) +
                                     " --width 32 --height 24 --reps 1 --warmup 0 --check-rays 200 --threads 1"
                                     " --variants default-builder -q --json");
    std::set<std::string> kernels;
    for (const auto& row : j.at("results")) {
        if (row.at("system") != "boxwood") continue;
        kernels.insert(row.at("kernel").get<std::string>());
        EXPECT_EQ(row.at("status"), "ok") << row.dump();
        if (row.at("kernel") == "single") {
            EXPECT_EQ(row.at("width"), 8);
            EXPECT_EQ(row.at("isa"), to_string(resolve_simd_isa(SimdIsa::auto_)));
        }
    }
    EXPECT_TRUE(kernels.count("single"));
    EXPECT_TRUE(kernels.count("bvh2"));
    EXPECT_TRUE(kernels.count("recursive"));
    EXPECT_TRUE(kernels.count("wide4-scalar"));
    EXPECT_TRUE(kernels.count("wide8-scalar"));
    if (simd_isa_supported(SimdIsa::avx2)) {
        EXPECT_TRUE(kernels.count("wide4-avx2"));
    }
}

}  // namespace
}  // namespace boxwood::test
