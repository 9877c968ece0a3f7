// `boxwood bench`: a tiny run is a smoke test of the whole harness (it must agree with brute
// force and emit the JSON of DESIGN.md s.5, checked field by field), plus the table, ray files,
// synthetic build-only runs and bad usage. Small images and --reps 1 keep it to seconds.
#include <gtest/gtest.h>

#include <iomanip>
#include <regex>
#include <sstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "boxwood/accel/accel.h"
#include "cli_support.h"
#include "grazing_case.h"

namespace boxwood::test {
namespace {

std::string tiny_options(int check_rays) {
    return " --width 64 --height 48 --reps 1 --warmup 0 --check-rays " + std::to_string(check_rays) +
           " --threads 1,2 -q";
}
const std::string tiny = tiny_options(300);

nlohmann::json bench_json(const std::string& args) {
    const CliResult r = run_cli("bench " + args + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    nlohmann::json j;
    // parse() refuses trailing content: stdout holds exactly one JSON object.
    EXPECT_NO_THROW(j = nlohmann::json::parse(r.out)) << "stdout:\n" << r.out;
    EXPECT_TRUE(j.is_object());
    return j;
}

bool is_count(const nlohmann::json& j) { return j.is_number_integer() && j.get<long long>() >= 0; }

/// The DESIGN.md s.5 fields of one row, and the checks the harness promises.
void expect_row(const nlohmann::json& row, const std::set<std::string>& workloads) {
    SCOPED_TRACE(row.dump());
    ASSERT_TRUE(row.is_object());
    for (const char* key : {"system", "accel", "builder", "kernel", "status"})
        ASSERT_TRUE(row.contains(key) && row[key].is_string()) << key;
    EXPECT_TRUE(row["system"] == "boxwood" || row["system"] == "embree");
    ASSERT_TRUE(row.contains("threads") && row["threads"].is_number_integer());
    EXPECT_GE(row["threads"].get<int>(), 1);
    ASSERT_TRUE(row.contains("build_ms") && row["build_ms"].is_number());
    EXPECT_GE(row["build_ms"].get<double>(), 0.0);
    EXPECT_EQ(row["status"], "ok");
    ASSERT_TRUE(row.contains("mrays_per_s") && row["mrays_per_s"].is_object());
    const std::string kernel = row["kernel"];
    const bool packet = kernel == "packet8" || kernel == "packet16";
    EXPECT_TRUE(kernel == "single" || kernel == "recursive" || packet || kernel == "bvh2" ||
                std::regex_match(kernel, std::regex("wide(4|8)-(scalar|avx2|avx512)")))
        << kernel;
    for (const auto& [name, value] : row["mrays_per_s"].items()) {
        EXPECT_TRUE(workloads.count(name)) << name;
        ASSERT_TRUE(value.is_number()) << name;
        EXPECT_GT(value.get<double>(), 0.0) << name;
        EXPECT_LE(row["mrays_per_s_min"][name].get<double>(), value.get<double>());
        EXPECT_GE(row["mrays_per_s_max"][name].get<double>(), value.get<double>());
    }
    // Packets run closest-hit primary (or file) rays only; every other row runs every workload.
    if (packet) {
        EXPECT_EQ(row["mrays_per_s"].size(), 1u);
        EXPECT_TRUE(row["mrays_per_s"].contains("primary") || row["mrays_per_s"].contains("file"));
    } else {
        EXPECT_EQ(row["mrays_per_s"].size(), workloads.size());
    }
    // Checked against brute force: nothing wrong on any workload it ran.
    ASSERT_TRUE(row.contains("check"));
    for (const auto& [name, c] : row["check"].items()) {
        EXPECT_EQ(c["status"], "ok") << name;
        EXPECT_EQ(c["wrong"], 0) << name;
        EXPECT_GT(c["rays"].get<int>(), 0) << name;
        EXPECT_EQ(c["agree"].get<int>() + c["tolerated"].get<int>(), c["rays"].get<int>()) << name;
    }
    if (row["system"] == "boxwood") {
        EXPECT_TRUE(row.contains("sah_cost") && row["sah_cost"].is_number());
        EXPECT_TRUE(row.contains("bytes") && is_count(row["bytes"]));
        if (row["accel"] == "bvh" && !packet) {  // packet rows have no per-ray counting pass
            EXPECT_TRUE(row.contains("order") && row["order"].is_string());
            ASSERT_TRUE(row.contains("counts"));
            for (const auto& [name, c] : row["counts"].items()) {
                EXPECT_GT(c["nodes_per_ray"].get<double>(), 0.0) << name;
                EXPECT_GE(c["triangles_per_ray"].get<double>(), 0.0) << name;
            }
        }
    }
}

/// Top-level fields every report carries.
void expect_report(const nlohmann::json& j) {
    for (const char* key : {"scene", "triangles", "results", "machine", "build", "embree", "reps", "threads"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j["results"].is_array());
    EXPECT_TRUE(j["build"]["git_commit"].is_string());
    EXPECT_TRUE(j["build"]["compiler"].is_string());
    EXPECT_TRUE(j["build"]["flags"].is_string());
    EXPECT_TRUE(j["machine"]["cpu"].is_string());
}

TEST(CliBench, SuzanneAgreesAndEmitsTheSchema) {
    const nlohmann::json j = bench_json(quoted(scene_path("suzanne.obj")) + " --vs embree --builder all" + tiny);
    expect_report(j);
    EXPECT_EQ(j["triangles"], 968);
    EXPECT_EQ(j["workloads"]["primary"]["rays"], 64 * 48);
    EXPECT_GT(j["workloads"]["diffuse"]["rays"].get<int>(), 0);
    EXPECT_EQ(j["workloads"]["diffuse"]["rays"], j["workloads"]["shadow"]["rays"]);
    EXPECT_EQ(j["camera"]["source"], "cameras.json (suzanne)");
    const std::set<std::string> workloads{"primary", "diffuse", "shadow"};
    std::set<std::string> kernels, builders, orders;
    int embree_rows = 0;
    std::set<int> threads;
    for (const auto& row : j["results"]) {
        expect_row(row, workloads);
        kernels.insert(row["kernel"].get<std::string>());
        threads.insert(row["threads"].get<int>());
        if (row["system"] == "embree") {
            ++embree_rows;
        } else {
            builders.insert(row["builder"].get<std::string>());
            orders.insert(row["order"].get<std::string>());
            if (j["embree"]["available"].get<bool>()) {
                EXPECT_TRUE(row.contains("ratio_to_embree"));
            }
        }
    }
    EXPECT_EQ(builders.size(), boxwood::bvh_builder_names().size());
    EXPECT_EQ(orders, (std::set<std::string>{"distance", "split-axis-sign", "centroid-axis"}));
    EXPECT_TRUE(kernels.count("single") && kernels.count("recursive"));
    // boxwood's packet rows, on 1 and 2 threads, beside the others.
    int boxwood_packets = 0;
    for (const auto& row : j["results"])
        boxwood_packets += row["system"] == "boxwood" && (row["kernel"] == "packet8" || row["kernel"] == "packet16");
    EXPECT_EQ(boxwood_packets, 4);
    EXPECT_EQ(threads, (std::set<int>{1, 2}));
    if (j["embree"]["available"].get<bool>()) {
        EXPECT_EQ(embree_rows, 4);  // single + packet16, on 1 and 2 threads
        EXPECT_TRUE(kernels.count("packet16"));
        // Each ratio divides by the Embree row it names at the same thread count: packet rows by
        // rtcIntersect16's on primary rays, every other row and workload by the single-ray row.
        auto embree_rate = [&](int threads, const std::string& kernel, const std::string& workload) {
            for (const auto& row : j["results"])
                if (row["system"] == "embree" && row["threads"] == threads && row["kernel"] == kernel)
                    return row["mrays_per_s"][workload].get<double>();
            ADD_FAILURE() << "no embree " << kernel << " row at " << threads << " threads";
            return 1.0;
        };
        int ratios = 0;
        for (const auto& row : j["results"]) {
            if (row["system"] != "boxwood") continue;
            SCOPED_TRACE(row.dump());
            const bool packet_row = row["kernel"].get<std::string>().rfind("packet", 0) == 0;
            for (const auto& [workload, ratio] : row["ratio_to_embree"].items()) {
                const std::string against = row["ratio_to_embree_kernel"][workload].get<std::string>();
                EXPECT_EQ(against, packet_row && workload == "primary" ? "packet16" : "single") << workload;
                EXPECT_DOUBLE_EQ(ratio.get<double>(), row["mrays_per_s"][workload].get<double>() /
                                                          embree_rate(row["threads"].get<int>(), against, workload));
                ++ratios;
            }
        }
        EXPECT_GT(ratios, 0);
    } else {
        EXPECT_EQ(embree_rows, 0);
        EXPECT_FALSE(j["notes"].empty());  // says it was built without Embree
    }
}

TEST(CliBench, BunnyWithBruteForceSampled) {
    // Under sanitizers the BVH and brute force only, on 100 checked rays: each structure's build on
    // the bunny and the brute-force answers for the checked rays took most of its 23 s there.
    const std::string accels = test::sanitized_build ? " --accel brute,bvh" : " --accel all";
    const nlohmann::json j = bench_json(quoted(scene_path("stanford_bunny.obj")) + " --vs embree --variants none" +
                                        accels + tiny_options(test::sanitized_build ? 100 : 300));
    expect_report(j);
    EXPECT_EQ(j["triangles"], 69451);
    bool brute = false;
    for (const auto& row : j["results"]) {
        expect_row(row, {"primary", "diffuse", "shadow"});
        if (row["accel"] == "brute") {
            brute = true;
            EXPECT_TRUE(row.contains("sampled_rays"));  // timed on a sample only
        }
        if (row.contains("agreement")) {
            for (const auto& [name, a] : row["agreement"].items()) {
                EXPECT_GE(a.get<double>(), 0.99) << name;
            }
        }
    }
    EXPECT_TRUE(brute);
}

TEST(CliBench, TableNamesTheSystems) {
    const CliResult r = run_cli("bench " + quoted(scene_path("suzanne.obj")) + " --vs embree --variants none" + tiny);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("boxwood"), std::string::npos);
    EXPECT_NE(r.out.find("Mrays/s"), std::string::npos);
    EXPECT_NE(r.out.find("embree"), std::string::npos);  // a row, or the built-without note
}

TEST(CliBench, RayFileIsWorkloadFile) {
    const std::string dir = temp_dir("CliBench_RayFile");
    const std::string rays = dir + "/primary.rays";
    write_rays_file(rays, camera_rays({-2.494f, 1.6f, 7.6f}, {-2.494f, 1.252f, 4.104f}, {0, 1, 0}, 40.0f, 32, 24));
    for (const char* any_hit : {"", " --any-hit"}) {
        const nlohmann::json j = bench_json(quoted(scene_path("suzanne.obj")) + " --rays " + quoted(rays) + any_hit +
                                            " --vs embree --variants none" + tiny);
        EXPECT_EQ(j["workloads"]["file"]["rays"], 32 * 24);
        for (const auto& row : j["results"]) {
            if (row["system"] == "embree" && row["kernel"] == "packet16" && *any_hit) {
                EXPECT_TRUE(row["mrays_per_s"].empty());  // boxwood's packets run any hit too
                continue;
            }
            expect_row(row, {"file"});
            EXPECT_TRUE(row["mrays_per_s"].contains("file"));
        }
    }
}

// The grazing case (grazing_case.h): Moller-Trumbore hits the triangle before tmax, the
// watertight test after it, neither near an edge or tmax by the check's tolerances. Brute force
// with Moller-Trumbore gives the Moller-Trumbore rows' answer, so the mismatch is the triangle
// test's, tolerated, not a traversal error that stops the row.
TEST(CliBench, MollerTrumboreRoundingOnAGrazingRayIsTolerated) {
    const std::string dir = temp_dir("CliBench_Grazing");
    const std::string obj = dir + "/sliver.obj", rays = dir + "/grazing.rays";
    std::ostringstream text;
    text << std::setprecision(9);  // 9 significant digits give the same floats back
    for (const Vec3& p : {test::grazed_triangle.p0, test::grazed_triangle.p1, test::grazed_triangle.p2})
        text << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
    text << "f 1 2 3\n";
    write_file(obj, text.str());
    write_rays_file(rays, {test::grazing_ray});
    for (const char* any_hit : {"", " --any-hit"}) {
        SCOPED_TRACE(any_hit);
        const nlohmann::json j = bench_json(quoted(obj) + " --rays " + quoted(rays) + any_hit +
                                            " --triangle-test moller-trumbore --variants none" + tiny);
        int tolerated = 0;
        for (const auto& row : j["results"]) {
            SCOPED_TRACE(row.dump());
            EXPECT_EQ(row["status"], "ok");
            if (row["system"] != "boxwood") continue;
            EXPECT_EQ(row["check"]["file"]["wrong"], 0);
            tolerated += row["check"]["file"]["tolerated"].get<int>();
        }
        EXPECT_GT(tolerated, 0);  // the two tests do disagree on this ray
    }
}

// A camera looking away from the scene: every primary ray misses, so there are no diffuse or
// shadow rays. Those workloads are not timed (no made-up 0 Mrays/s, no 0/0 ratio printed as nan).
TEST(CliBench, CameraLookingAwayTimesOnlyPrimaryRays) {
    const std::string args = quoted(scene_path("suzanne.obj")) + " --eye 0,0,50 --target 0,0,60 --vs embree --variants none" + tiny;
    const nlohmann::json j = bench_json(args);
    EXPECT_EQ(j["workloads"]["diffuse"]["rays"], 0);
    EXPECT_EQ(j["workloads"]["shadow"]["rays"], 0);
    int noted = 0;  // once, though two thread counts ran (--threads 1,2)
    for (const auto& n : j["notes"]) noted += n.get<std::string>() == "workload diffuse has no rays: not timed";
    EXPECT_EQ(noted, 1) << j["notes"].dump();
    for (const auto& row : j["results"]) {
        SCOPED_TRACE(row.dump());
        EXPECT_FALSE(row["mrays_per_s"].contains("diffuse"));
        EXPECT_FALSE(row["mrays_per_s"].contains("shadow"));
        EXPECT_TRUE(row["mrays_per_s"].contains("primary"));
        if (row.contains("ratio_to_embree")) {
            EXPECT_FALSE(row["ratio_to_embree"].contains("shadow"));
        }
        if (row.contains("counts")) {
            EXPECT_FALSE(row["counts"].contains("diffuse"));  // no 0/0 counts
        }
    }
    const CliResult table = run_cli("bench " + args);
    ASSERT_EQ(table.status, 0) << table.err;
    EXPECT_FALSE(std::regex_search(table.out, std::regex(R"((^|[\s/-])nan($|\s))"))) << table.out;
}

TEST(CliBench, SyntheticBuildOnly) {
    const nlohmann::json j = bench_json("--synthetic 2000 --build-only --builder all --variants none --vs embree"
                                        " --threads 1 -q");
    EXPECT_EQ(j["triangles"], 2000);
    EXPECT_EQ(j["scene"], "synthetic-2000");
    for (const auto& row : j["results"]) {
        EXPECT_GE(row["build_ms"].get<double>(), 0.0);
        EXPECT_TRUE(row["mrays_per_s"].empty());
    }
}

TEST(CliBench, BadUsageExitsTwo) {
    const std::string suzanne = quoted(scene_path("suzanne.obj"));
    for (const std::string args :
         {"--accel foo", "--builder nope", "--builder binned-sah,nope", "--threads -1", "--threads x",
          "--reps 0", "--vs optix", "--any-hit", "--width 0", "--variants some", "--no-such-option",
          "--eye 1,2,3", "--leaf-size 0", "--light 1,2", "--fov 200", "--warmup -1", "--fov 0",
          "--eye 0,0,0 --target 0,0,0", "--eye 0,0,5 --target 0,0,0 --up 0,0,1", "--up 0,0,0"}) {
        const CliResult r = run_cli("bench " + suzanne + " " + args + " -q");
        EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
        EXPECT_TRUE(is_one_line(r.err)) << args << "\n" << r.err;
        EXPECT_TRUE(r.out.empty()) << args;
    }
    const CliResult capped = run_cli("bench --synthetic 100 --max-triangles 99 --build-only -q");
    EXPECT_EQ(capped.status, 2) << capped.err;
    EXPECT_NE(capped.err.find("--max-triangles 99"), std::string::npos) << capped.err;
}

TEST(CliBench, MissingSceneExitsOne) {
    const CliResult r = run_cli("bench /no/such/scene.obj --json -q");
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("/no/such/scene.obj"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace boxwood::test
