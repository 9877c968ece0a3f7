// `boxwood` usage: --help, unknown subcommands and options, bad values (exit 2, one line).
#include <gtest/gtest.h>

#include <string>

#include "cli_support.h"

namespace boxwood::test {
namespace {

TEST(CliHelp, TopLevelHelpExitsZeroAndListsSubcommands) {
    const CliResult r = run_cli("--help");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("raycast"), std::string::npos);
    EXPECT_NE(r.out.find("stats"), std::string::npos);
}

TEST(CliHelp, RaycastHelpListsItsOptions) {
    const CliResult r = run_cli("raycast --help");
    EXPECT_EQ(r.status, 0) << r.err;
    for (const char* option : {"--rays", "--out", "--any-hit", "--accel", "--builder", "--threads",
                               "--leaf-size", "--bins", "--order", "--kernel", "--triangle-test",
                               "--sah-traversal-cost", "--sah-intersection-cost", "--quiet"})
        EXPECT_NE(r.out.find(option), std::string::npos) << option;
}

TEST(CliHelp, StatsHelpMentionsTheBuiltInScene) {
    const CliResult r = run_cli("stats --help");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("built-in"), std::string::npos);
    EXPECT_NE(r.out.find("--json"), std::string::npos);
    EXPECT_NE(r.out.find("--leaf-size"), std::string::npos);
}

TEST(CliHelp, VersionExitsZero) {
    const CliResult r = run_cli("--version");
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("boxwood"), std::string::npos);
}

/// Runs `args`, expects exit 2 and one stderr line that contains every `needle`.
void expect_usage_error(const std::string& args, std::initializer_list<std::string> needles) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << args << "\n[" << r.err << "]";
    EXPECT_TRUE(r.out.empty()) << args << "\n" << r.out;
    for (const std::string& needle : needles)
        EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": expected '" << needle << "' in\n" << r.err;
}

TEST(CliUsage, NoSubcommand) { expect_usage_error("", {}); }

TEST(CliUsage, UnknownSubcommand) { expect_usage_error("frobnicate", {"frobnicate"}); }

TEST(CliUsage, UnknownTopLevelOption) { expect_usage_error("--frobnicate", {"--frobnicate"}); }

TEST(CliUsage, UnknownOption) {
    expect_usage_error("stats --frobnicate", {"--frobnicate"});
    expect_usage_error("raycast x.obj --rays a.rays --out b.hits --frobnicate", {"--frobnicate"});
}

TEST(CliUsage, UnknownNames) {
    expect_usage_error("stats --accel foo", {"--accel", "foo"});
    expect_usage_error("stats --builder foo", {"--builder", "foo"});
    expect_usage_error("stats --order foo", {"--order", "foo"});
    expect_usage_error("stats --kernel foo", {"--kernel", "foo"});
    expect_usage_error("stats --triangle-test foo", {"--triangle-test", "foo"});
    expect_usage_error("raycast x.obj --rays a.rays --out b.hits --accel foo", {"--accel", "foo"});
    expect_usage_error("raycast x.obj --rays a.rays --out b.hits --builder foo", {"--builder", "foo"});
}

TEST(CliUsage, OutOfRangeNumbers) {
    expect_usage_error("stats --leaf-size 0", {"--leaf-size", "0"});
    expect_usage_error("stats --leaf-size -3", {"--leaf-size", "-3"});
    expect_usage_error("stats --bins 1", {"--bins", "1"});
    expect_usage_error("stats --builder sbvh --sbvh-budget 0.5", {"--sbvh-budget", "0.5"});
    expect_usage_error("stats --builder sbvh --sbvh-budget 5", {"--sbvh-budget", "5"});
    expect_usage_error("stats --threads -1", {"--threads", "-1"});
    expect_usage_error("stats --sah-traversal-cost -1", {"--sah-traversal-cost"});
    expect_usage_error("stats --sah-intersection-cost 0", {"--sah-intersection-cost"});
    expect_usage_error("stats --sah-intersection-cost nan", {"--sah-intersection-cost"});
    expect_usage_error("raycast x.obj --rays a.rays --out b.hits --threads -2", {"--threads", "-2"});
}

TEST(CliUsage, NotANumber) {
    expect_usage_error("stats --threads abc", {"--threads", "abc"});
    expect_usage_error("stats --leaf-size 2.5", {"--leaf-size"});
    expect_usage_error("stats --bins", {"--bins"});
}

TEST(CliUsage, MissingRequiredRaycastOptions) {
    expect_usage_error("raycast", {"SCENE"});
    expect_usage_error("raycast x.obj --out b.hits", {"--rays"});
    expect_usage_error("raycast x.obj --rays a.rays", {"--out"});
}

TEST(CliUsage, TooManyScenes) { expect_usage_error("stats a.obj b.obj", {"b.obj"}); }

TEST(CliUsage, OutputKindMustMatchQueryKind) {
    // Checked before any file is read, so the (missing) scene does not matter.
    expect_usage_error("raycast x.obj --rays a.rays --out b.hits --any-hit", {"--out", "b.hits"});
    expect_usage_error("raycast x.obj --rays a.rays --out b.occ", {"--out", "b.occ"});
}

TEST(CliUsage, BadUsageWinsOverAMissingFile) {
    // Options are validated before the scene is loaded: a typo is reported as a typo.
    expect_usage_error("stats /nonexistent/scene.obj --accel foo", {"--accel"});
}

TEST(CliFailure, MissingSceneFileNamesThePath) {
    const std::string path = temp_dir("cli_missing_scene") + "/no_such_scene.obj";
    for (const std::string& command : {std::string("stats ") + quoted(path) + " --json",
                                       std::string("stats ") + quoted(path),
                                       "raycast " + quoted(path) + " --rays a.rays --out b.hits"}) {
        const CliResult r = run_cli(command);
        EXPECT_EQ(r.status, 1) << command << "\n" << r.err;
        EXPECT_TRUE(is_one_line(r.err)) << r.err;
        EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
    }
}

}  // namespace
}  // namespace boxwood::test
