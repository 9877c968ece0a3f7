// `boxwood convergence` end to end (JSON schema, CSV, variance images, scene targets, bad
// arguments exit 2) and `boxwood render --target-error` (adaptive sampling: the spp map,
// determinism across threads, a tighter target costs more samples, bad arguments exit 2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace boxwood::test {
namespace {

const std::string small = " --width 12 --height 12 --trials 4 --quiet";

void expect_usage_error(const std::string& args, const std::string& needle) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
    EXPECT_EQ(r.out, "") << args;
}

/// A greyscale PFM ("Pf", little-endian, rows bottom-up) as rows top-down.
std::vector<float> read_pfm(const std::string& path, int& width, int& height) {
    const std::string bytes = read_bytes(path);
    std::istringstream in(bytes);
    std::string magic;
    double scale = 0;
    in >> magic >> width >> height >> scale;
    in.get();
    if (magic != "Pf" || scale >= 0 || width <= 0 || height <= 0) return {};
    const std::size_t header = std::size_t(in.tellg());
    std::vector<float> out(std::size_t(width) * std::size_t(height));
    if (bytes.size() != header + out.size() * 4) return {};
    for (int y = 0; y < height; ++y)
        std::memcpy(&out[std::size_t(y) * std::size_t(width)], &bytes[header + std::size_t(height - 1 - y) * std::size_t(width) * 4],
                    std::size_t(width) * 4);
    return out;
}

TEST(CliConvergence, JsonHasSlopesAndPointsForEverySampler) {
    const std::string dir = temp_dir("convergence_json");
    const CliResult r = run_cli("convergence --pattern gradient --spp 1,4,16 --json" + small + " --csv " +
                                quoted(dir + "/c.csv"));
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);  // stdout is exactly one JSON object
    ASSERT_TRUE(j["slopes"].is_object());
    ASSERT_EQ(j["slopes"].size(), 7u);
    for (const char* name : {"random", "uniform", "stratified", "halton", "hammersley", "sobol", "r2"}) {
        ASSERT_TRUE(j["slopes"].contains(name)) << name;
        EXPECT_TRUE(j["slopes"][name].is_number()) << name;
        EXPECT_TRUE(j["fits"][name]["ci95"].is_array()) << name;
    }
    EXPECT_EQ(j["fits"]["uniform"]["quantity"], "mse");
    EXPECT_EQ(j["fits"]["random"]["quantity"], "variance");
    ASSERT_TRUE(j["points"].is_array());
    EXPECT_EQ(j["points"].size(), 7u * 3u);  // every sampler takes 1, 4 and 16 as they are
    std::set<std::string> seen;
    for (const auto& p : j["points"]) {
        ASSERT_TRUE(p["sampler"].is_string());
        ASSERT_TRUE(p["spp"].is_number_integer());
        ASSERT_TRUE(p["variance"].is_number());
        ASSERT_TRUE(p["mse"].is_number());
        EXPECT_GE(p["variance"].get<double>(), 0.0);
        EXPECT_GT(p["mse"].get<double>(), 0.0);
        seen.insert(p["sampler"].get<std::string>());
    }
    EXPECT_EQ(seen.size(), 7u);
    EXPECT_LT(j["slopes"]["random"].get<double>(), -0.7);
    EXPECT_GT(j["slopes"]["random"].get<double>(), -1.3);
    EXPECT_EQ(j["target"]["name"], "gradient");
    // The CSV holds the same rows.
    const std::string csv = read_bytes(dir + "/c.csv");
    EXPECT_EQ(csv.rfind("sampler,spp,variance,mse,seconds\n", 0), 0u);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 22);
}

TEST(CliConvergence, DefaultTargetAndTextOutput) {
    const CliResult r = run_cli("convergence --samplers random,sobol --spp 1,4" + small);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("random"), std::string::npos);
    EXPECT_NE(r.out.find("sobol"), std::string::npos);
    const CliResult help = run_cli("convergence --help");
    EXPECT_EQ(help.status, 0);
    EXPECT_NE(help.out.find("zoneplate pattern"), std::string::npos) << help.out;  // says which default
}

TEST(CliConvergence, VarianceImagesAreWritten) {
    const std::string dir = temp_dir("convergence_images");
    const CliResult r = run_cli("convergence --pattern edge --samplers stratified --spp 4,16 --json" + small +
                                " --variance-images " + quoted(dir));
    ASSERT_EQ(r.status, 0) << r.err;
    int w = 0, h = 0;
    const std::vector<float> ref = read_pfm(dir + "/reference.pfm", w, h);
    ASSERT_EQ(ref.size(), 144u);
    const std::vector<float> var = read_pfm(dir + "/variance-stratified-4.pfm", w, h);
    ASSERT_EQ(var.size(), 144u);
    // Variance only where the edge crosses a pixel (reference strictly between 0 and 1).
    for (std::size_t i = 0; i < var.size(); ++i)
        if (ref[i] == 0.0f || ref[i] == 1.0f) {
            EXPECT_EQ(var[i], 0.0f) << i;
        }
    double total = 0;
    for (float v : var) total += v;
    EXPECT_GT(total, 0.0);
    EXPECT_TRUE(file_exists(dir + "/variance-stratified-16.pfm"));
}

TEST(CliConvergence, SceneTargetWithAnIntegrator) {
    const CliResult r = run_cli("convergence builtin --integrator ao --samplers random --spp 1,2,4 --reference-spp 16 "
                                "--width 8 --height 8 --trials 3 --json --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["target"]["kind"], "scene");
    EXPECT_EQ(j["target"]["integrator"], "ao");
    EXPECT_EQ(j["points"].size(), 3u);
    EXPECT_GT(j["points"][0]["variance"].get<double>(), 0.0);  // ambient occlusion is noisy
}

TEST(CliConvergence, BadArgumentsExitTwo) {
    expect_usage_error("convergence --samplers random,blue" + small, "blue");
    expect_usage_error("convergence --samplers ," + small, "--samplers");
    expect_usage_error("convergence --spp 0,4" + small, "--spp");
    expect_usage_error("convergence --spp 4,x" + small, "'x'");
    expect_usage_error("convergence --spp 4 --trials 1 --width 8", "--trials 1");
    expect_usage_error("convergence --pattern checkerboard" + small, "checkerboard");
    expect_usage_error("convergence builtin --pattern edge" + small, "--pattern");
    expect_usage_error("convergence --region 0,0,20,4" + small, "--region");
    expect_usage_error("convergence --region 0,0,4" + small, "--region");
    expect_usage_error("convergence --width 0", "--width 0");
    expect_usage_error("convergence builtin --integrator whitted" + small, "whitted");
    expect_usage_error("convergence --fit-min-spp 0" + small, "--fit-min-spp");
    expect_usage_error("convergence --pattern edge --integrator path" + small, "--integrator");  // unused = error
    expect_usage_error("convergence --reference-spp 64" + small, "--reference-spp");
    expect_usage_error("convergence --bogus" + small, "--bogus");
    // One count (or one above --fit-min-spp) cannot give a slope: the JSON promises a number.
    expect_usage_error("convergence --spp 16,16" + small, "two different counts");
    expect_usage_error("convergence --spp 4,16 --fit-min-spp 8" + small, "two different counts");
    expect_usage_error("convergence builtin --reference-spp 20000000" + small, "--reference-spp");
    const CliResult missing = run_cli("convergence /nonexistent/scene.obj" + small);
    EXPECT_EQ(missing.status, 1) << missing.err;
    EXPECT_NE(missing.err.find("/nonexistent/scene.obj"), std::string::npos) << missing.err;
    // Unwritable outputs fail before the measurement (exit 1, naming the path).
    const CliResult csv = run_cli("convergence --csv /nonexistent/dir/c.csv" + small);
    EXPECT_EQ(csv.status, 1) << csv.err;
    EXPECT_NE(csv.err.find("/nonexistent/dir/c.csv"), std::string::npos) << csv.err;
    const CliResult images = run_cli("convergence --variance-images /nonexistent/dir" + small);
    EXPECT_EQ(images.status, 1) << images.err;
}

// ---- render --target-error ----

const std::string adaptive = " --width 24 --height 18 --integrator ao --spp 4 --max-spp 64 --quiet";

TEST(CliRenderAdaptive, SppMapIsDeterministicAndWithinBounds) {
    const std::string dir = temp_dir("render_adaptive");
    const auto run = [&](const std::string& name, const std::string& extra) {
        const CliResult r = run_cli("render -o " + quoted(dir + "/" + name + ".exr") + " --spp-map " +
                                    quoted(dir + "/" + name + ".pfm") + adaptive + extra);
        EXPECT_EQ(r.status, 0) << r.err;
        int w = 0, h = 0;
        std::vector<float> map = read_pfm(dir + "/" + name + ".pfm", w, h);
        EXPECT_EQ(w, 24);
        EXPECT_EQ(h, 18);
        return map;
    };
    const std::vector<float> one = run("t1", " --target-error 0.1 --threads 1");
    const std::vector<float> two = run("t2", " --target-error 0.1 --threads 2");
    ASSERT_EQ(one.size(), 24u * 18u);
    EXPECT_EQ(one, two);
    EXPECT_EQ(read_bytes(dir + "/t1.exr"), read_bytes(dir + "/t2.exr"));
    // Counts are 4 * 2^k up to 64, and they differ across the image (flat pixels stop early).
    std::set<float> counts(one.begin(), one.end());
    for (float c : counts) EXPECT_TRUE(c == 4 || c == 8 || c == 16 || c == 32 || c == 64) << c;
    EXPECT_GE(counts.size(), 2u);
    // A tighter target takes more samples; a loose one fewer.
    const std::vector<float> tight = run("tight", " --target-error 0.05");
    const std::vector<float> loose = run("loose", " --target-error 0.3");
    double sum_tight = 0, sum_one = 0, sum_loose = 0;
    for (std::size_t i = 0; i < one.size(); ++i) {
        sum_tight += tight[i];
        sum_one += one[i];
        sum_loose += loose[i];
        EXPECT_GE(tight[i], one[i]);
    }
    EXPECT_GT(sum_tight, sum_one);
    EXPECT_LT(sum_loose, sum_one);
    // The PNG map is written too.
    const CliResult png = run_cli("render -o " + quoted(dir + "/p.png") + " --spp-map " + quoted(dir + "/m.png") +
                                  adaptive + " --target-error 0.05");
    ASSERT_EQ(png.status, 0) << png.err;
    EXPECT_EQ(read_bytes(dir + "/m.png").substr(1, 3), "PNG");
}

TEST(CliRenderAdaptive, BadArgumentsExitTwo) {
    const std::string out = " -o " + quoted(temp_dir("render_adaptive_bad") + "/x.png") + " --width 8 --height 8";
    expect_usage_error("render --target-error -1" + out, "--target-error");
    expect_usage_error("render --target-error 0.1 --sampler stratified" + out, "stratified");
    expect_usage_error("render --target-error 0.1 --sampler hammersley" + out, "hammersley");
    expect_usage_error("render --target-error 0.1 --spp 16 --max-spp 8" + out, "--max-spp 8");
    expect_usage_error("render --spp-map m.png" + out, "--target-error");
    expect_usage_error("render --target-error 0.1 --spp-map m.tiff" + out, "m.tiff");
    // A missing folder for the map is found before rendering (exit 1, nothing written).
    const std::string dir = temp_dir("render_adaptive_missing_folder");
    const CliResult r = run_cli("render -o " + quoted(dir + "/x.png") + " --width 8 --height 8 --target-error 0.1" +
                                " --spp-map " + quoted(dir + "/no/such/m.exr"));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_FALSE(file_exists(dir + "/x.png"));
}

}  // namespace
}  // namespace boxwood::test
