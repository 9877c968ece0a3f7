// `boxwood stats`: the JSON contract (DESIGN.md s.5) on the built-in scene and the bunny, and
// the readable table.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace boxwood::test {
namespace {

/// Runs `stats ARGS --json`, expects success and exactly one JSON object on stdout.
nlohmann::json stats_json(const std::string& args) {
    const CliResult r = run_cli("stats " + args + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    nlohmann::json j;
    // parse() refuses trailing content, so this also checks that nothing else is on stdout.
    EXPECT_NO_THROW(j = nlohmann::json::parse(r.out)) << "stdout:\n" << r.out;
    EXPECT_TRUE(j.is_object());
    return j;
}

void expect_contract_fields(const nlohmann::json& j) {
    for (const char* key : {"triangles", "build_ms", "sah_cost", "nodes", "leaves", "max_depth", "bytes",
                            "degenerate", "leaf_size", "bytes_per_triangle", "load_ms"})
        EXPECT_TRUE(j.contains(key) && j.at(key).is_number()) << key << " in " << j.dump();
    for (const char* key : {"accel", "builder", "scene"})
        EXPECT_TRUE(j.contains(key) && j.at(key).is_string()) << key << " in " << j.dump();
}

TEST(CliStats, BuiltInSceneJson) {
    const nlohmann::json j = stats_json("");
    expect_contract_fields(j);
    EXPECT_EQ(j.at("accel"), "bvh");
    EXPECT_EQ(j.at("builder"), "binned-sah");
    EXPECT_EQ(j.at("leaf_size"), 4);
    EXPECT_GT(j.at("triangles").get<int>(), 15000);
    EXPECT_LT(j.at("triangles").get<int>(), 25000);
    EXPECT_EQ(j.at("degenerate"), 0);
    EXPECT_GT(j.at("nodes").get<int>(), 1);
    EXPECT_EQ(j.at("width"), 8);  // the default: the wide BVH (inner nodes + leaves)
    EXPECT_GT(j.at("nodes").get<int>(), j.at("leaves").get<int>());
    const nlohmann::json binary = stats_json("--bvh-width 2");
    EXPECT_EQ(binary.at("nodes").get<int>(), 2 * binary.at("leaves").get<int>() - 1);  // a binary tree
    EXPECT_GT(j.at("sah_cost").get<double>(), 0.0);
    EXPECT_GT(j.at("bytes").get<double>(), 0.0);
}

TEST(CliStats, BuiltInSceneIsDeterministic) {
    const nlohmann::json a = stats_json("--threads 1"), b = stats_json("");
    for (const char* key : {"triangles", "nodes", "leaves", "max_depth", "bytes"}) EXPECT_EQ(a.at(key), b.at(key)) << key;
    EXPECT_NEAR(a.at("sah_cost").get<double>(), b.at("sah_cost").get<double>(),
                1e-9 * a.at("sah_cost").get<double>());
}

TEST(CliStats, EveryBuilderOnTheBuiltInScene) {
    for (const char* builder : {"median-alternate", "median-longest", "sweep-sah", "binned-sah", "sbvh"}) {
        const nlohmann::json j = stats_json(std::string("--builder ") + builder + " --leaf-size 2");
        expect_contract_fields(j);
        EXPECT_EQ(j.at("builder"), builder);
        EXPECT_EQ(j.at("leaf_size"), 2);
        EXPECT_GT(j.at("leaves").get<int>(), 1) << builder;
        // Only the sbvh may reference a triangle from several leaves; it reports how often.
        EXPECT_EQ(j.contains("references"), std::string(builder) == "sbvh") << builder;
        EXPECT_EQ(j.contains("sbvh_budget"), std::string(builder) == "sbvh") << builder;
    }
}

TEST(CliStats, BruteForceIsOneLeaf) {
    const nlohmann::json j = stats_json("--accel brute");
    expect_contract_fields(j);
    EXPECT_EQ(j.at("accel"), "brute");
    EXPECT_EQ(j.at("leaves"), 1);
    // DESIGN.md s.3: one leaf holding every (non-degenerate) triangle costs their number.
    EXPECT_DOUBLE_EQ(j.at("sah_cost").get<double>(),
                     j.at("triangles").get<double>() - j.at("degenerate").get<double>());
}

TEST(CliStats, BunnyJson) {
    const std::string bunny = scene_path("stanford_bunny.obj");
    const nlohmann::json j = stats_json(quoted(bunny));
    expect_contract_fields(j);
    EXPECT_EQ(j.at("triangles"), 69451);
    EXPECT_EQ(j.at("scene"), bunny);
    EXPECT_EQ(j.at("accel"), "bvh");
    EXPECT_EQ(j.at("builder"), "binned-sah");
}

TEST(CliStats, QuietJsonHasNoLog) {
    const CliResult r = run_cli("stats --json --quiet");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(CliStats, ReadableTable) {
    const CliResult r = run_cli("stats --quiet");
    EXPECT_EQ(r.status, 0) << r.err;
    for (const char* word : {"triangles", "builder", "SAH cost", "nodes", "leaves", "max depth", "bytes"})
        EXPECT_NE(r.out.find(word), std::string::npos) << word << " in\n" << r.out;
    EXPECT_EQ(r.out.find('{'), std::string::npos) << "table output is not JSON";
}

}  // namespace
}  // namespace boxwood::test
