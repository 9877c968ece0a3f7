// `boxwood render` end to end: bad input exits 2 naming the option and value; tiny renders
// write PNG and EXR; --focus-at; determinism across --threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_support.h"

namespace boxwood::test {
namespace {

const std::string tiny = " --width 24 --height 18 --spp 1 --quiet";

void expect_usage_error(const std::string& args, const std::string& needle) {
    const CliResult r = run_cli("render " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
}

TEST(CliRender, BadInputExitsTwoNamingTheOptionAndValue) {
    const std::string out = " -o " + quoted(temp_dir("render_bad") + "/x.png");
    expect_usage_error("--spp 0" + out, "--spp 0");
    expect_usage_error("--spp 20000000" + out, "at most 16777216");
    expect_usage_error("--aperture -0.5" + out, "--aperture -0.5");
    expect_usage_error("--focus-distance -1" + out, "--focus-distance -1");
    expect_usage_error("--fov 0" + out, "--fov 0");
    expect_usage_error("--fov 180" + out, "--fov 180");
    expect_usage_error("--fov -5" + out, "--fov -5");
    expect_usage_error("--width 0" + out, "--width 0");
    expect_usage_error("--height 0" + out, "--height 0");
    expect_usage_error("--width 1000000 --height 1000000" + out, "--width 1000000");
    expect_usage_error("--sampler blue" + out, "blue");
    expect_usage_error("--integrator whitted" + out, "whitted");
    expect_usage_error("--accel octtree" + out, "octtree");
    expect_usage_error("--eye 0,0,5 --target 0,0,0 --up 0,0,1" + out, "--up 0,0,1");
    expect_usage_error("--eye 1,2" + out, "--eye 1,2");
    expect_usage_error("--focus-surface cylinder" + out, "cylinder");
    expect_usage_error("--focus-at 700,2" + out, "--focus-at 700,2");
    expect_usage_error("--focus-at 1,1 --focus-distance 2" + out, "focus");
    expect_usage_error("-o image.tiff", "image.tiff");
    expect_usage_error("--max-depth 0" + out, "--max-depth 0");
}

TEST(CliRender, MissingSceneExitsOne) {
    const CliResult r = run_cli("render /nonexistent/scene.obj -o x.png");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("/nonexistent/scene.obj"), std::string::npos) << r.err;
}

TEST(CliRender, WritesPngAndExrAtomically) {
    const std::string dir = temp_dir("render_out");
    for (const char* name : {"a.png", "b.exr"}) {
        const std::string path = dir + "/" + name;
        const CliResult r = run_cli("render -o " + quoted(path) + tiny + " --variance");
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_EQ(r.out, "");
        const std::string bytes = read_bytes(path);
        ASSERT_GT(bytes.size(), 8u);
        if (std::string(name) == "a.png") EXPECT_EQ(bytes.substr(1, 3), "PNG");
        else EXPECT_EQ(bytes.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));  // OpenEXR magic
    }
    // Only the two images: no temporary files left behind.
    int files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 2);
}

TEST(CliRender, EveryIntegratorAndSamplerRuns) {
    const std::string dir = temp_dir("render_all");
    for (const char* integrator : {"path", "ao", "normals", "depth", "heatmap"}) {
        const CliResult r = run_cli(std::string("render --integrator ") + integrator + " -o " + quoted(dir + "/i.png") +
                                    " --width 24 --height 18 --spp 1");
        EXPECT_EQ(r.status, 0) << integrator << r.err;
        if (std::string(integrator) == "heatmap") {
            EXPECT_NE(r.err.find("heatmap scale"), std::string::npos) << r.err;
        }
    }
    for (const char* sampler : {"random", "uniform", "stratified", "halton", "hammersley", "sobol", "r2"}) {
        const CliResult r = run_cli(std::string("render --sampler ") + sampler + " -o " + quoted(dir + "/s.png") + tiny);
        EXPECT_EQ(r.status, 0) << sampler << r.err;
    }
}

TEST(CliRender, SameSeedIsBitIdenticalAcrossThreadCounts) {
    const std::string dir = temp_dir("render_threads");
    const CliResult a = run_cli("render -o " + quoted(dir + "/1.exr") + " --width 24 --height 18 --quiet --spp 2 --threads 1 --seed 9");
    const CliResult b = run_cli("render -o " + quoted(dir + "/2.exr") + " --width 24 --height 18 --quiet --spp 2 --threads 2 --seed 9");
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    EXPECT_EQ(read_bytes(dir + "/1.exr"), read_bytes(dir + "/2.exr"));
}

TEST(CliRender, PacketsDoNotChangeTheImage) {
    // Camera rays in 4x4-pixel packets (the default) or one by one: the same bytes, for every
    // integrator that takes the packets' first hits, a stateless and a fixed-pattern sampler.
    const std::string dir = temp_dir("render_packets");
    for (const char* integrator : {"path", "ao", "normals", "depth"})
        for (const char* sampler : {"sobol", "stratified"}) {
            const std::string common = std::string(" --width 37 --height 22 --quiet --spp 3 --integrator ") +
                                       integrator + " --sampler " + sampler;
            const CliResult a = run_cli("render -o " + quoted(dir + "/p.exr") + common);
            const CliResult b = run_cli("render -o " + quoted(dir + "/s.exr") + common + " --no-packets");
            ASSERT_EQ(a.status, 0) << a.err;
            ASSERT_EQ(b.status, 0) << b.err;
            EXPECT_EQ(read_bytes(dir + "/p.exr"), read_bytes(dir + "/s.exr")) << integrator << " " << sampler;
        }
}

TEST(CliRender, FocusAtSetsTheFocusDistanceToTheHit) {
    // A quad at z = -2 filling the view of a camera at the origin looking down -z.
    const std::string dir = temp_dir("render_focus_at");
    write_file(dir + "/quad.obj", "v -5 -5 -2\nv 5 -5 -2\nv 5 5 -2\nv -5 5 -2\nf 1 2 3 4\n");
    const std::string base = "render " + quoted(dir + "/quad.obj") + " -o " + quoted(dir + "/f.png") +
                             " --width 16 --height 16 --spp 1 --eye 0,0,0 --target 0,0,-1 --aperture 0.1 --focus-at ";
    const CliResult plane = run_cli(base + "0,0");
    ASSERT_EQ(plane.status, 0) << plane.err;
    EXPECT_NE(plane.err.find("focus 2.0000"), std::string::npos) << plane.err;  // along the axis
    const CliResult sphere = run_cli(base + "8,8 --focus-surface sphere");
    ASSERT_EQ(sphere.status, 0) << sphere.err;
    EXPECT_NE(sphere.err.find("focus 2.00"), std::string::npos) << sphere.err;  // centre ray: distance 2
    const CliResult miss = run_cli("render " + quoted(dir + "/quad.obj") + " -o " + quoted(dir + "/m.png") +
                                   " --width 16 --height 16 --eye 0,0,0 --target 0,0,1 --focus-at 3,3");
    EXPECT_EQ(miss.status, 2) << miss.err;
    EXPECT_NE(miss.err.find("--focus-at 3,3"), std::string::npos) << miss.err;
}

TEST(CliRender, HelpExplainsSampleCountRounding) {
    const CliResult r = run_cli("render --help");
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("next square"), std::string::npos);
    EXPECT_NE(r.out.find("power of two"), std::string::npos);
}

}  // namespace
}  // namespace boxwood::test
