// `boxwood convergence [SCENE] [--pattern P] [--samplers all|A,B] [--spp 1,4,..] [--trials M] --json`:
// measures per-pixel variance and MSE against spp for each sampler and fits the log-log slope
// (the lab itself lives in boxwood/render/analysis/convergence.h).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "boxwood/core/error.h"
#include "boxwood/core/strings.h"
#include "boxwood/geometry/default_scene.h"
#include "boxwood/io/atomic_file.h"
#include "boxwood/io/image.h"
#include "boxwood/io/import.h"
#include "boxwood/render/analysis/convergence.h"
#include "boxwood/render/camera/camera.h"
#include "boxwood/render/integrator/integrator.h"
#include "boxwood/render/renderer.h"
#include "commands.h"
#include "render_setup.h"

namespace boxwood::cli {

namespace {

using namespace boxwood::render;
using namespace boxwood::render::analysis;

constexpr const char* default_pattern = "zoneplate";

struct ConvergenceArgs {
    std::string scene, pattern, samplers = "all", spp = "1,4,16,64,256,1024", region, csv, images;
    std::string integrator = "ao";
    int trials = 16, width = 64, height = 64, reference_spp = 4096, max_depth = 8, fit_min_spp = 1;
    std::uint64_t seed = 0;
    bool json = false, quiet = false;
    AccelArgs accel;
    ImportLimits limits;
    std::vector<CLI::Option*> scene_only;  ///< options that mean nothing for a pattern
};

ConvergenceArgs convergence_args;

std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, ',')) parts.push_back(part);
    if (!text.empty() && text.back() == ',') parts.emplace_back();
    return parts;
}

int parse_int(const std::string& option, const std::string& text, const std::string& part) {
    std::size_t used = 0;
    long v = 0;
    try {
        v = std::stol(part, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != part.size() || v < -(1l << 30) || v > (1l << 30))
        throw InvalidArgument(option + " " + text + ": '" + part + "' is not an integer");
    return int(v);
}

std::vector<SamplerKind> parse_samplers(const std::string& text) {
    std::vector<SamplerKind> out;
    if (text == "all") {
        for (const auto& name : sampler_names()) out.push_back(parse_sampler_kind(name));
        return out;
    }
    for (const std::string& name : split(text)) {
        try {
            out.push_back(parse_sampler_kind(name));
        } catch (const InvalidArgument& e) {
            throw InvalidArgument("--samplers " + text + ": " + e.what());
        }
    }
    if (out.empty()) throw InvalidArgument("--samplers: empty list (expected all or names such as random,sobol)");
    return out;
}

std::string json_number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

}  // namespace

CLI::App* add_convergence_command(CLI::App& app, ConvergenceArgs& a) {
    CLI::App* cmd = app.add_subcommand(
        "convergence",
        std::string("Measure how fast each sampler converges: for each sampler and spp, render M independent trials "
                    "(seeds SEED+1..SEED+M) of a target, take every pixel's variance across trials and its mean "
                    "squared error against a reference, average them over the image (or --region), and fit the "
                    "log-log slope of variance against spp with a 95% interval. Targets: a procedural --pattern "
                    "seen through the camera's pixel samples (exact pixel integrals as reference), or the pixels of "
                    "a real render of SCENE with --integrator through the camera render would choose, as a pinhole "
                    "(reference: a --reference-spp sobol render). With no "
                    "SCENE and no --pattern the target is the ") + default_pattern + " pattern.");
    cmd->add_option("SCENE", a.scene, "Scene file: .obj, .ply, .gltf or .glb, or 'builtin' for the built-in scene");
    cmd->add_option("--pattern", a.pattern, "Procedural target: " + join_names(pattern_names()));
    cmd->add_option("--samplers", a.samplers, "all, or a comma-separated list of " + join_names(sampler_names()))
        ->capture_default_str();
    cmd->add_option("--spp", a.spp, "Comma-separated samples per pixel, each >= 1 (rounded per sampler as render does)")
        ->capture_default_str();
    cmd->add_option("--trials", a.trials, "Independent trials M per (sampler, spp), >= 2")->capture_default_str();
    a.scene_only.push_back(
        cmd->add_option("--integrator", a.integrator, "With SCENE: " + join_names(integrator_names()))->capture_default_str());
    a.scene_only.push_back(cmd->add_option("--max-depth", a.max_depth, "With SCENE and path: path segments")->capture_default_str());
    cmd->add_option("--width", a.width, "Image width in pixels")->capture_default_str();
    cmd->add_option("--height", a.height, "Image height in pixels")->capture_default_str();
    cmd->add_option("--region", a.region, "Average over pixels [x0,x1) x [y0,y1) given as x0,y0,x1,y1 (default: all)");
    cmd->add_option("--seed", a.seed, "Base seed: trial t uses seed+t")->capture_default_str();
    a.scene_only.push_back(cmd->add_option("--reference-spp", a.reference_spp, "With SCENE: spp of the sobol reference render")
                               ->capture_default_str());
    cmd->add_option("--fit-min-spp", a.fit_min_spp, "Fit the slope over the points with spp >= this")->capture_default_str();
    cmd->add_option("--csv", a.csv, "Also write sampler,spp,variance,mse,seconds rows to this CSV file");
    cmd->add_option("--variance-images", a.images,
                    "Write each point's per-pixel variance (variance-<sampler>-<spp>.pfm) and the reference "
                    "(reference.pfm) into this existing folder");
    cmd->add_flag("--json", a.json, "Print one JSON object on stdout (slopes, fits, points) and nothing else");
    cmd->add_flag("-q,--quiet", a.quiet, "No progress lines on stderr (errors are still reported)");
    add_accel_options(*cmd, a.accel);
    add_limit_options(*cmd, a.limits);
    return cmd;
}

int run_convergence_command(const ConvergenceArgs& a) {
    // 1. Validate everything before any work.
    const BuildOptions build = to_build_options(a.accel);
    if (!a.scene.empty() && !a.pattern.empty())
        throw InvalidArgument("--pattern " + a.pattern + ": give either SCENE or --pattern, not both");
    const bool use_scene = !a.scene.empty();
    if (!use_scene)
        for (const CLI::Option* o : a.scene_only)
            if (o->count() > 0)
                throw InvalidArgument(o->get_name() + ": needs a SCENE (a pattern has no integrator or reference render)");
    const PatternKind pattern_kind = parse_pattern_kind(a.pattern.empty() ? default_pattern : a.pattern);
    if (a.width < 1 || a.width > 8192) throw InvalidArgument("--width " + std::to_string(a.width) + ": must be in 1..8192");
    if (a.height < 1 || a.height > 8192) throw InvalidArgument("--height " + std::to_string(a.height) + ": must be in 1..8192");
    ConvergenceOptions options;
    options.samplers = parse_samplers(a.samplers);
    for (const std::string& part : split(a.spp)) {
        const int v = parse_int("--spp", a.spp, part);
        if (v < 1 || v > (1 << 20)) throw InvalidArgument("--spp " + a.spp + ": '" + part + "' must be in 1..1048576");
        options.spp.push_back(v);
    }
    if (options.spp.empty()) throw InvalidArgument("--spp: empty list");
    options.trials = a.trials;
    if (a.trials > 100000) throw InvalidArgument("--trials " + std::to_string(a.trials) + ": at most 100000");
    options.seed = a.seed;
    options.fit_min_spp = a.fit_min_spp;
    options.keep_images = !a.images.empty();
    options.region = {0, 0, a.width, a.height};
    if (!a.region.empty()) {
        const auto parts = split(a.region);
        if (parts.size() != 4) throw InvalidArgument("--region " + a.region + ": expected x0,y0,x1,y1");
        options.region = {parse_int("--region", a.region, parts[0]), parse_int("--region", a.region, parts[1]),
                          parse_int("--region", a.region, parts[2]), parse_int("--region", a.region, parts[3])};
    }
    options.validate(a.width, a.height);
    IntegratorParams ip;
    if (use_scene) {
        try {
            ip.kind = parse_integrator_kind(a.integrator);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument("--integrator " + a.integrator + ": " + e.what());
        }
        if (a.max_depth < 1) throw InvalidArgument("--max-depth " + std::to_string(a.max_depth) + ": must be >= 1");
        ip.max_depth = a.max_depth;
        if (a.reference_spp < 1 || a.reference_spp > (1 << 24))
            throw InvalidArgument("--reference-spp " + std::to_string(a.reference_spp) + ": must be in 1..16777216");
    }
    if (!a.images.empty() && !std::filesystem::is_directory(a.images))
        throw IoError(a.images + ": --variance-images folder does not exist");
    if (!a.csv.empty()) {  // fail before the measurement, not after it
        const std::filesystem::path folder = std::filesystem::path(a.csv).parent_path();
        if (!folder.empty() && !std::filesystem::is_directory(folder))
            throw IoError(a.csv + ": cannot write CSV: folder " + folder.string() + " does not exist");
    }

    // 2. The target: a pattern with exact pixel integrals, or a scene and its reference render.
    std::vector<double> reference;
    TrialRenderer trial;
    std::unique_ptr<Pattern> pattern;
    std::unique_ptr<RenderScene> render_scene;
    std::unique_ptr<ThinLensCamera> camera;
    std::unique_ptr<Integrator> integrator;
    std::string target_name;
    if (!use_scene) {
        pattern = std::make_unique<Pattern>(pattern_kind, a.width, a.height);
        target_name = to_string(pattern_kind);
        reference = pattern->reference();
        trial = pattern_trials(*pattern, a.accel.threads);
    } else {
        const bool builtin = a.scene == "builtin";
        const Scene scene = builtin ? make_default_render_scene() : load_scene(a.scene, a.limits);
        const std::string path = builtin ? std::string() : a.scene;
        target_name = builtin ? "built-in scene" : a.scene;
        const Camera c = choose_camera(scene, path, "", 40.0f, float(a.width) / float(a.height));
        CameraParams cp;
        cp.eye = c.eye;
        cp.target = c.target;
        cp.up = c.up;
        cp.fov_deg = c.fov_deg;
        cp.validate();
        camera = std::make_unique<ThinLensCamera>(cp, a.width, a.height);  // pinhole: only the pixel dimension is film
        render_scene = std::make_unique<RenderScene>(
            RenderScene::build(scene, build, material_mapping_for(path), default_environment(scene)));
        integrator = make_integrator(*render_scene, ip);
        log_line(a.quiet, "loaded " + target_name + ": " + std::to_string(scene.triangle_count()) + " triangles");
        const auto render_luminance = [&, threads = a.accel.threads](SamplerKind kind, int spp, std::uint64_t seed,
                                                                     std::span<float> out) {
            RenderOptions ro;
            ro.width = a.width;
            ro.height = a.height;
            ro.spp = spp;
            ro.sampler = kind;
            ro.seed = seed;
            ro.threads = threads;
            ro.max_memory = a.limits.max_memory;
            const Film film = boxwood::render::render(*render_scene, *camera, *integrator, ro);
            for (std::size_t p = 0; p < out.size(); ++p)
                out[p] = 0.2126f * film.rgb[3 * p] + 0.7152f * film.rgb[3 * p + 1] + 0.0722f * film.rgb[3 * p + 2];
        };
        log_line(a.quiet, "reference: " + std::to_string(a.reference_spp) + " spp sobol");
        std::vector<float> ref(std::size_t(a.width) * std::size_t(a.height));
        render_luminance(SamplerKind::sobol, a.reference_spp, a.seed ^ 0x5eedf00dcafe1234ull, ref);
        reference.assign(ref.begin(), ref.end());
        trial = render_luminance;
    }

    // 3. The trials, with a progress line per point on stderr.
    const auto start = std::chrono::steady_clock::now();
    const ConvergenceProgress progress = [&](int done, int total, SamplerKind kind, int spp) {
        if (a.quiet || spp == 0) return;
        char buf[160];
        std::snprintf(buf, sizeof buf, "[%d/%d] %s, %d spp, %d trials (%.1f s so far)", done + 1, total,
                      to_string(kind).c_str(), spp, a.trials, ms_since(start) / 1e3);
        log_line(false, buf);
    };
    const ConvergenceResult result = run_convergence(trial, reference, a.width, a.height, options, progress);

    // 4. Outputs.
    if (!a.images.empty()) {
        const std::filesystem::path dir(a.images);
        std::vector<float> ref(reference.begin(), reference.end());
        write_pfm((dir / "reference.pfm").string(), a.width, a.height, ref);
        for (const ConvergencePoint& p : result.points)
            write_pfm((dir / ("variance-" + to_string(p.sampler) + "-" + std::to_string(p.spp) + ".pfm")).string(),
                      a.width, a.height, p.variance_image);
    }
    if (!a.csv.empty()) {
        std::ostringstream csv;
        csv << "sampler,spp,variance,mse,seconds\n";
        for (const ConvergencePoint& p : result.points)
            csv << to_string(p.sampler) << ',' << p.spp << ',' << json_number_text(p.variance) << ','
                << json_number_text(p.mse) << ',' << json_number_text(p.seconds) << '\n';
        const std::string text = csv.str();
        write_file_atomically(a.csv, text.data(), text.size());
    }
    nlohmann::ordered_json j;
    nlohmann::ordered_json target;
    target["kind"] = use_scene ? "scene" : "pattern";
    target["name"] = target_name;
    if (use_scene) {
        target["integrator"] = to_string(ip.kind);
        target["reference_spp"] = a.reference_spp;
    }
    j["target"] = target;
    j["width"] = a.width;
    j["height"] = a.height;
    j["region"] = {options.region.x0, options.region.y0, options.region.x1, options.region.y1};
    j["trials"] = a.trials;
    j["seed"] = a.seed;
    j["fit_min_spp"] = a.fit_min_spp;
    nlohmann::ordered_json slopes = nlohmann::ordered_json::object(), fits = nlohmann::ordered_json::object();
    for (const auto& [kind, fit] : result.fits) {
        const auto number = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
        slopes[to_string(kind)] = number(fit.slope);
        fits[to_string(kind)] = {{"slope", number(fit.slope)},
                                 {"intercept", number(fit.intercept)},
                                 {"stderr", number(fit.stderr_slope)},
                                 {"ci95", {number(fit.ci_low), number(fit.ci_high)}},
                                 {"points", fit.points},
                                 {"quantity", fit.quantity}};
    }
    j["slopes"] = slopes;
    j["fits"] = fits;
    nlohmann::ordered_json points = nlohmann::ordered_json::array();
    for (const ConvergencePoint& p : result.points)
        points.push_back({{"sampler", to_string(p.sampler)},
                          {"spp", p.spp},
                          {"variance", p.variance},
                          {"mse", p.mse},
                          {"seconds", p.seconds}});
    j["points"] = points;
    if (a.json) {
        std::cout << j.dump(2) << "\n";
    } else {
        std::printf("%-11s %14s  %-18s %s\n", "sampler", "slope", "95% interval", "of");
        for (const auto& [kind, fit] : result.fits)
            std::printf("%-11s %14.3f  [%7.3f, %7.3f]  %s\n", to_string(kind).c_str(), fit.slope, fit.ci_low, fit.ci_high,
                        fit.quantity.c_str());
        std::printf("\n%-11s %6s %14s %14s\n", "sampler", "spp", "variance", "mse");
        for (const ConvergencePoint& p : result.points)
            std::printf("%-11s %6d %14.6g %14.6g\n", to_string(p.sampler).c_str(), p.spp, p.variance, p.mse);
    }
    return 0;
}

namespace {
const bool convergence_registered = register_command(
    {"convergence", [](CLI::App& app) { return add_convergence_command(app, convergence_args); },
     [] { return run_convergence_command(convergence_args); }});
}  // namespace

}  // namespace boxwood::cli
