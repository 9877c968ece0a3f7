// The benchmark's driver: scene -> workloads -> brute-force reference -> per thread count:
// build every system, check it, count its work, time it (interleaved repetitions) -> report.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "bench_harness.h"
#include "boxwood/accel/brute_force.h"
#include "boxwood/core/error.h"
#include "boxwood/geometry/procedural.h"
#include "boxwood/io/camera_list.h"
#include "boxwood/io/import.h"
#include "boxwood/io/ray_file.h"
#include "checking.h"
#include "report.h"
#include "systems.h"
#include "workloads.h"

namespace boxwood::bench {

namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

constexpr double build_budget_ms = 1500.0;     // repeat builds while they stay under this
constexpr std::size_t count_rays_max = 131072;  // rays per workload in the counting pass

void progress(const BenchConfig& cfg, const std::string& message) {
    if (!cfg.quiet) std::cerr << "boxwood bench: " << message << std::endl;
}

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

struct Summary {
    double median = 0, min = 0, max = 0;
};
Summary summarize(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    Summary s;
    if (v.empty()) return s;
    const std::size_t n = v.size();
    s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    s.min = v.front();
    s.max = v.back();
    return s;
}

/// One pass of `system` over `workload` on `threads` threads; returns seconds.
double run_pass(const System& system, const Workload& workload, PassOutput out, int threads,
                tbb::task_arena& arena) {
    const std::size_t items = system.work_items(workload);
    const auto start = Clock::now();
    if (threads == 1) {
        system.trace(workload, 0, items, out);
    } else {
        // About 1024 rays per chunk whatever the item size (a ray or a 16-ray packet).
        const std::size_t grain =
            std::max<std::size_t>(1, workload.rays.empty() ? 1 : 1024 * items / workload.rays.size());
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items, grain),
                              [&](const tbb::blocked_range<std::size_t>& r) {
                                  system.trace(workload, r.begin(), r.end(), out);
                              });
        });
    }
    return seconds_since(start);
}

/// A system's answers for one workload, kept to compare systems with each other.
struct Answers {
    std::vector<Hit> hits;
    std::vector<std::uint8_t> occluded;
    PassOutput output() { return {hits, occluded}; }
};

/// The boxwood rows asked for, as build options (threads set by the caller).
std::vector<BuildOptions> boxwood_rows(const BenchConfig& cfg) {
    std::vector<BuildOptions> rows;
    for (const std::string& accel : cfg.accels) {
        BuildOptions o = cfg.base;
        o.accel = accel;
        if (accel != "bvh") {
            rows.push_back(o);
            continue;
        }
        const bool has_default = std::find(cfg.builders.begin(), cfg.builders.end(), "binned-sah") != cfg.builders.end();
        for (const std::string& builder : cfg.builders) {
            o.builder = builder;
            o.kernel = TraversalKernel::iterative;
            o.order = TraversalOrder::distance;
            rows.push_back(o);  // the fast kernel (width and ISA as asked, auto by default)
            const bool default_builder = has_default ? builder == "binned-sah" : builder == cfg.builders.front();
            const bool variants = cfg.variants == Variants::all ||
                                  (cfg.variants == Variants::default_builder && default_builder);
            if (!variants) continue;
            const int fast_width = resolve_bvh_width(o);
            const SimdIsa fast_isa = resolve_simd_isa(o.isa);
            BuildOptions binary = o;
            binary.width = 2;
            binary.isa = SimdIsa::auto_;
            if (fast_width != 2) rows.push_back(binary);  // the binary BVH's fast kernel (reference twin)
            BuildOptions r = binary;
            r.kernel = TraversalKernel::recursive;
            rows.push_back(r);  // the textbook twin
            for (TraversalOrder order : {TraversalOrder::split_axis_sign, TraversalOrder::centroid_axis}) {
                BuildOptions p = binary;
                p.order = order;
                rows.push_back(p);  // each other order policy
            }
            if (!default_builder) continue;
            for (int width : {4, 8}) {  // every other wide width x ISA this CPU runs (default builder only)
                for (SimdIsa isa : {SimdIsa::scalar, SimdIsa::avx2, SimdIsa::avx512}) {
                    if (!simd_isa_supported(isa) || (width == fast_width && isa == fast_isa)) continue;
                    BuildOptions w = o;
                    w.width = width;
                    w.isa = isa;
                    rows.push_back(w);
                }
            }
        }
    }
    return rows;
}

/// The options of the packet rows: the first row that is the wide BVH's fast kernel (the
/// packet kernels' structure and triangle test), or null (no packet rows).
const BuildOptions* packet_row_options(const std::vector<BuildOptions>& rows) {
    for (const BuildOptions& o : rows)
        if (o.accel == "bvh" && o.kernel == TraversalKernel::iterative && o.order == TraversalOrder::distance &&
            resolve_bvh_width(o) != 2)
            return &o;
    return nullptr;
}

Json vec_json(Vec3 v) { return Json::array({v.x, v.y, v.z}); }

}  // namespace

Json run_bench(const BenchConfig& cfg) {
    Json report;
    Json notes = Json::array();
    report["tool"] = "boxwood bench";

    // --- Scene -------------------------------------------------------------------------------
    auto start = Clock::now();
    Scene scene;
    std::vector<Triangle> triangles;
    std::string scene_name;
    BBox bounds;
    if (cfg.synthetic > 0) {
        triangles = make_synthetic_triangles(cfg.synthetic, cfg.seed);
        for (const Triangle& t : triangles) bounds.extend(t.p0).extend(t.p1).extend(t.p2);
        scene_name = "synthetic-" + std::to_string(cfg.synthetic);
    } else {
        scene = cfg.scene.empty() ? make_builtin_scene() : load_scene(cfg.scene, cfg.limits);
        triangles = scene.triangles();
        bounds = scene.bounds();
        scene_name = cfg.scene.empty() ? "built-in" : cfg.scene;
    }
    const double load_ms = 1e3 * seconds_since(start);
    progress(cfg, "loaded " + scene_name + ": " + std::to_string(triangles.size()) + " triangles");
    report["scene"] = scene_name;
    report["triangles"] = triangles.size();
    report["load_ms"] = load_ms;
    report["bounds"] = {{"lo", vec_json(bounds.lo)}, {"hi", vec_json(bounds.hi)}};
    const float diagonal = bounds.is_empty() ? 0.0f : length(bounds.extent());
    const float tmin = 1e-4f * diagonal;

    // --- Workloads ---------------------------------------------------------------------------
    std::vector<Workload> workloads;
    if (!cfg.build_only) {
        if (!cfg.rays_file.empty()) {
            Workload w{"file", cfg.any_hit, read_rays(cfg.rays_file)};
            report["rays_file"] = cfg.rays_file;
            workloads.push_back(std::move(w));
        } else {
            ResolvedCamera cam;
            if (cfg.eye && cfg.target) {
                cam.camera.eye = *cfg.eye;
                cam.camera.target = *cfg.target;
                if (cfg.up) cam.camera.up = *cfg.up;
                if (cfg.fov_deg) cam.camera.fov_deg = *cfg.fov_deg;
                cam.source = "command line";
            } else {
                if (cfg.synthetic == 0) {
                    if (auto listed = boxwood::find_listed_camera(cfg.scene, cfg.cameras_file))
                        cam = {listed->camera, "cameras.json (" + listed->key + ")"};
                }
                if (cam.source.empty() && scene.camera) cam = {*scene.camera, "glTF"};
                if (cam.source.empty()) cam = {framing_camera(bounds), "framing of the bounds"};
                if (cfg.fov_deg) cam.camera.fov_deg = *cfg.fov_deg;
                if (cfg.up) cam.camera.up = *cfg.up;
            }
            {
                // NaN primary rays would "benchmark" nothing: refuse a camera that cannot look.
                const Vec3 view = cam.camera.target - cam.camera.eye;
                if (view == Vec3{0, 0, 0})
                    throw InvalidArgument("--eye/--target: the camera's eye and target are the same point");
                const Vec3 side = cross(view, cam.camera.up);
                if (!(length(side) > 1e-6f * length(view) * length(cam.camera.up)))
                    throw InvalidArgument("--up: zero or parallel to the view direction");
            }
            report["camera"] = {{"eye", vec_json(cam.camera.eye)}, {"target", vec_json(cam.camera.target)},
                                {"up", vec_json(cam.camera.up)}, {"fov_deg", cam.camera.fov_deg},
                                {"source", cam.source}};
            report["image"] = {{"width", cfg.width}, {"height", cfg.height}};
            Workload primary{"primary", false, make_primary_rays(cam.camera, cfg.width, cfg.height)};
            primary.width = cfg.width;
            primary.height = cfg.height;
            // The diffuse and shadow rays start at the primary hits, found once with the default BVH.
            BuildOptions finder = cfg.base;
            finder.accel = "bvh";
            finder.builder = "binned-sah";
            finder.threads = 0;
            std::vector<Hit> hits(primary.rays.size());
            build_accel(triangles, finder)->intersect_batch(primary.rays, hits, 0);
            const Vec3 light = cfg.light ? *cfg.light : default_light(bounds);
            Workload diffuse{"diffuse", false, make_diffuse_rays(triangles, primary.rays, hits, tmin, cfg.seed)};
            Workload shadow{"shadow", true, make_shadow_rays(primary.rays, hits, light, tmin)};
            report["light"] = vec_json(light);
            report["light_rule"] = cfg.light ? "given with --light" : light_rule();
            workloads.push_back(std::move(primary));
            workloads.push_back(std::move(diffuse));
            workloads.push_back(std::move(shadow));
        }
        Json wj;
        for (const Workload& w : workloads) {
            Json one{{"rays", w.rays.size()}, {"any_hit", w.any_hit}};
            if (w.name == "primary") one["per"] = "pixel centre";
            if (w.name == "diffuse") one.update({{"per", "primary hit"}, {"tmin", tmin}, {"seed", cfg.seed},
                                                 {"distribution", "cosine about the geometric normal facing the ray"}});
            if (w.name == "shadow") one.update({{"per", "primary hit"}, {"tmin", tmin}, {"tmax", "distance to the light"}});
            wj[w.name] = one;
            progress(cfg, "workload " + w.name + ": " + std::to_string(w.rays.size()) + " rays");
        }
        report["workloads"] = wj;
    }
    report["reps"] = cfg.reps;
    report["warmup"] = "at least one pass and " + std::to_string(cfg.warmup_seconds) + " s per system and workload";
    report["threads"] = cfg.threads;

    // --- Brute-force reference on a sample, before anything is timed ----------------------------
    // The sample shrinks on big scenes so that the check stays at about 1e9 triangle tests.
    const std::size_t check_rays = std::clamp<std::size_t>(
        std::size_t(1e9 / double(std::max<std::size_t>(triangles.size(), 1)) / std::max<std::size_t>(workloads.size(), 1)),
        std::size_t(std::min<std::uint64_t>(64, cfg.check_rays)), std::size_t(cfg.check_rays));
    std::vector<Reference> references;
    // For rows whose test is not watertight: a mismatch this brute force gives too is the
    // triangle test's, not the traversal's (check_against). Made only when such a row has one.
    std::unique_ptr<BruteForce> brute_mt;
    if (!workloads.empty()) {
        start = Clock::now();
        BruteForce brute(triangles, TriangleTest::watertight);
        for (const Workload& w : workloads) references.push_back(make_reference(brute, w, check_rays));
        progress(cfg, "brute-force reference on " + std::to_string(check_rays) + " rays per workload: " +
                          std::to_string(int(1e3 * seconds_since(start))) + " ms");
    }
    report["check"] = {{"reference", "brute force, watertight test"},
                       {"sample_rays_per_workload", workloads.empty() ? 0 : references.front().indices.size()},
                       {"rule", "agree: same prim, both miss, or both hit with t within 1e-5 relative (a tie); "
                                "tolerated: a mismatch within 1e-4 barycentric of an edge or 1e-4 relative of "
                                "tmin/tmax, or (a row whose triangle test is not watertight) one that brute force "
                                "with the Moller-Trumbore test gives too; anything else is wrong and the row is "
                                "not timed"}};

    // Brute force is O(triangles) per ray: it is timed on every k-th ray only.
    const std::size_t brute_rays = std::max<std::size_t>(
        16, std::size_t(double(cfg.brute_budget) / double(std::max<std::size_t>(triangles.size(), 1))));
    std::vector<Workload> brute_subsets;
    std::vector<std::vector<std::uint32_t>> brute_indices;
    for (const Workload& w : workloads) {
        brute_indices.push_back(spaced_indices(w.rays.size(), brute_rays));
        Workload sub{w.name, w.any_hit, {}};
        for (std::uint32_t i : brute_indices.back()) sub.rays.push_back(w.rays[i]);
        brute_subsets.push_back(std::move(sub));
    }
    if (std::find(cfg.accels.begin(), cfg.accels.end(), "brute") != cfg.accels.end() && !workloads.empty())
        notes.push_back("(*) brute force is O(triangles) per ray: it is timed on " +
                        std::to_string(brute_subsets.front().rays.size()) +
                        " evenly spaced rays per workload (at most " + std::to_string(cfg.brute_budget) +
                        " triangle tests per pass); its agreement is over those rays");

    const bool want_embree = cfg.vs_embree && embree_available();
    if (cfg.vs_embree && !embree_available())
        notes.push_back("--vs embree: this boxwood was built WITHOUT Embree (BOXWOOD_WITH_EMBREE=OFF or "
                        "libembree-dev missing); no embree rows");
    report["embree"] = {{"requested", cfg.vs_embree}, {"available", embree_available()}};
    if (embree_available()) {
        report["embree"]["version"] = embree_version();
        report["embree"]["native_ray16"] = embree_native_ray16();
        report["embree"]["build_quality"] = "medium (default), scene flags none";
        report["embree"]["bytes_source"] = "rtcSetDeviceMemoryMonitorFunction: live bytes after commit "
                                           "(BVH + vertex and index buffers of the triangle soup)";
    }

    // --- Per thread count: build, check, count, time ------------------------------------------
    Json results = Json::array();
    std::map<std::string, Json> counts_by_structure;  // counting pass once per structure
    const std::vector<BuildOptions> rows = boxwood_rows(cfg);
    for (const int threads : cfg.threads) {
        tbb::task_arena arena(threads);
        std::vector<std::unique_ptr<System>> systems;
        for (BuildOptions o : rows) {
            o.threads = threads;
            progress(cfg, "building boxwood " + o.accel + (o.accel == "bvh" ? " " + o.builder : "") + " (" +
                              to_string(o.kernel) + ", " + to_string(o.order) + ", width " +
                              std::to_string(resolve_bvh_width(o)) + ", " + to_string(resolve_simd_isa(o.isa)) + ") on " + std::to_string(threads) +
                              " thread(s)");
            systems.push_back(make_boxwood_system(triangles, o, cfg.reps, build_budget_ms));
        }
        // The packet rows: the default BVH (first fast row's options) through intersect_packet.
        if (const BuildOptions* fast = packet_row_options(rows)) {
            for (int lanes : {8, 16}) {
                BuildOptions o = *fast;
                o.threads = threads;
                progress(cfg, "building boxwood bvh " + o.builder + " for packet" + std::to_string(lanes) + " on " +
                                  std::to_string(threads) + " thread(s)");
                systems.push_back(make_boxwood_packet_system(triangles, o, lanes, cfg.reps, build_budget_ms));
            }
        }
        if (want_embree) {
            progress(cfg, "building embree on " + std::to_string(threads) + " thread(s)");
            auto scene_handle = build_embree_scene(triangles, threads, cfg.reps, build_budget_ms);
            systems.push_back(make_embree_single(scene_handle));
            systems.push_back(make_embree_packet16(scene_handle));
        }
        const System* embree_single = nullptr;
        for (const auto& s : systems)
            if (s->system == "embree" && s->kernel == "single") embree_single = s.get();

        std::vector<Json> row_json(systems.size());
        for (std::size_t k = 0; k < systems.size(); ++k) {
            const System& s = *systems[k];
            Json& j = row_json[k];
            j["system"] = s.system;
            j["accel"] = s.accel;
            j["builder"] = s.builder;
            j["kernel"] = s.kernel;
            if (!s.order.empty()) j["order"] = s.order;
            if (s.width) j["width"] = *s.width;
            if (!s.isa.empty()) j["isa"] = s.isa;
            j["triangle_test"] = s.triangle_test;
            j["threads"] = threads;
            const Summary b = summarize(s.build_ms);
            j["build_ms"] = b.median;
            j["build_ms_min"] = b.min;
            j["build_ms_max"] = b.max;
            j["build_reps"] = s.build_ms.size();
            if (s.sah_cost) j["sah_cost"] = *s.sah_cost;
            if (s.bytes) j["bytes"] = *s.bytes;
            if (s.nodes) j["nodes"] = *s.nodes;
            if (s.leaves) j["leaves"] = *s.leaves;
            if (s.max_depth) j["max_depth"] = *s.max_depth;
            j["mrays_per_s"] = Json::object();
        }

        // Check every system against brute force on the sample (not timed).
        std::vector<std::vector<bool>> correct(systems.size(), std::vector<bool>(workloads.size(), false));
        for (std::size_t k = 0; k < systems.size(); ++k) {
            Json check = Json::object();
            bool all_ok = true;
            for (std::size_t w = 0; w < workloads.size(); ++w) {
                if (!systems[k]->supports(workloads[w])) continue;
                if (systems[k]->accel == "brute" && systems[k]->triangle_test == "watertight") {
                    correct[k][w] = true;  // the reference itself
                    check[workloads[w].name] = {{"rays", references[w].indices.size()}, {"agree", references[w].indices.size()},
                                                {"tolerated", 0}, {"wrong", 0}, {"status", "ok"}, {"reference", true}};
                    continue;
                }
                CheckResult c = check_against(*systems[k], workloads[w], references[w]);
                if (!c.ok() && systems[k]->triangle_test != "watertight") {
                    if (!brute_mt) brute_mt = std::make_unique<BruteForce>(triangles, TriangleTest::moller_trumbore);
                    c = check_against(*systems[k], workloads[w], references[w], brute_mt.get());
                }
                correct[k][w] = c.ok();
                all_ok = all_ok && c.ok();
                check[workloads[w].name] = {{"rays", c.rays}, {"agree", c.agree}, {"tolerated", c.tolerated},
                                            {"wrong", c.wrong}, {"status", c.ok() ? "ok" : "wrong"}};
                if (!c.ok())
                    progress(cfg, "WRONG: " + systems[k]->label() + " disagrees with brute force on " +
                                      std::to_string(c.wrong) + " of " + std::to_string(c.rays) + " " +
                                      workloads[w].name + " rays: not timed");
            }
            row_json[k]["check"] = check;
            row_json[k]["status"] = all_ok ? "ok" : "wrong";
        }
        brute_mt.reset();  // a copy of the triangles, not needed past the check

        // Work per ray (nodes visited, triangles tested) from a counting pass outside timing.
        for (std::size_t k = 0; k < systems.size(); ++k) {
            const System& s = *systems[k];
            TraversalCounters probe;
            if (s.system != "boxwood" || !s.count_one(Ray{}, probe)) continue;
            const std::string key = s.accel + "/" + s.builder + "/" + s.kernel + "/" + s.order;
            if (!counts_by_structure.count(key)) {
                Json counts = Json::object();
                for (const Workload& w : workloads) {
                    if (w.any_hit || w.rays.empty()) continue;  // counts are of closest-hit traversal
                    const auto idx = spaced_indices(w.rays.size(), s.accel == "brute" ? 16 : count_rays_max);
                    TraversalCounters total;
                    for (std::uint32_t i : idx) s.count_one(w.rays[i], total);
                    const double n = double(std::max<std::size_t>(idx.size(), 1));
                    counts[w.name] = {{"rays", idx.size()}, {"nodes_per_ray", double(total.nodes_visited) / n},
                                      {"triangles_per_ray", double(total.triangles_tested) / n}};
                }
                counts_by_structure[key] = counts;
            }
            row_json[k]["counts"] = counts_by_structure[key];
        }

        // Timing: per workload, one warm-up pass per system, then `reps` rounds in which every
        // system runs once (interleaved, so drift and turbo affect all rows alike).
        for (std::size_t w = 0; w < workloads.size(); ++w) {
            const Workload& full = workloads[w];
            if (full.rays.empty()) {
                // E.g. no primary ray hit the scene, so there are no diffuse or shadow rays, or an
                // empty ray file. A rate of 0 rays over no time would be a made-up number, so the
                // workload is absent from the rows.
                const std::string why = "workload " + full.name + " has no rays: not timed";
                if (std::find(notes.begin(), notes.end(), Json(why)) == notes.end()) {
                    progress(cfg, why);
                    notes.push_back(why);
                }
                continue;
            }
            std::vector<std::size_t> active;
            for (std::size_t k = 0; k < systems.size(); ++k)
                if (systems[k]->supports(full) && correct[k][w]) active.push_back(k);
            std::vector<Answers> answers(systems.size());
            std::vector<std::vector<double>> rates(systems.size());
            auto workload_of = [&](std::size_t k) -> const Workload& {
                return systems[k]->sampled ? brute_subsets[w] : full;
            };
            for (std::size_t k : active) {
                const Workload& wl = workload_of(k);
                systems[k]->prepare(wl);
                if (wl.any_hit) answers[k].occluded.resize(wl.rays.size());
                else answers[k].hits.resize(wl.rays.size());
            }
            progress(cfg, "timing " + full.name + " on " + std::to_string(threads) + " thread(s): " +
                              std::to_string(active.size()) + " systems x " + std::to_string(cfg.reps) + " passes");
            // Warm-up: at least one pass and warmup_seconds per system (caches, page faults of
            // the answer buffers, and the thread pool settling after the builds).
            for (std::size_t k : active) {
                double spent = 0.0;
                do spent += run_pass(*systems[k], workload_of(k), answers[k].output(), threads, arena);
                while (spent < cfg.warmup_seconds);
            }
            for (int rep = 0; rep < cfg.reps; ++rep)
                for (std::size_t k : active) {
                    const Workload& wl = workload_of(k);
                    const double s = run_pass(*systems[k], wl, answers[k].output(), threads, arena);
                    rates[k].push_back(double(wl.rays.size()) / s * 1e-6);
                }
            // Agreement with Embree's single-ray row (else the first row) over the whole workload.
            std::size_t ref_k = systems.size();
            for (std::size_t k : active)
                if (systems[k].get() == embree_single) ref_k = k;
            if (ref_k == systems.size())
                for (std::size_t k : active)
                    if (!systems[k]->sampled) { ref_k = k; break; }
            for (std::size_t k : active) {
                Json& j = row_json[k];
                const Summary r = summarize(rates[k]);
                j["mrays_per_s"][full.name] = r.median;
                j["mrays_per_s_min"][full.name] = r.min;
                j["mrays_per_s_max"][full.name] = r.max;
                if (systems[k]->sampled) j["sampled_rays"][full.name] = brute_subsets[w].rays.size();
                if (ref_k == systems.size() || ref_k == k) continue;
                std::size_t agree = 0, n = 0;
                const bool sub = systems[k]->sampled;
                const std::size_t count = sub ? brute_indices[w].size() : full.rays.size();
                for (std::size_t q = 0; q < count; ++q, ++n) {
                    const std::size_t i = sub ? brute_indices[w][q] : q;
                    agree += full.any_hit ? answers[k].occluded[q] == answers[ref_k].occluded[i]
                                          : hits_agree(answers[k].hits[q], answers[ref_k].hits[i]);
                }
                j["agreement"][full.name] = n ? double(agree) / double(n) : 1.0;
                j["agreement_with"] = systems[ref_k]->label();
            }
        }
        // Ratios to Embree at the same thread count: a boxwood packet row against Embree's
        // packet16 row (rtcIntersect16, the bar issue 7 sets for packets) on the workloads that
        // row ran, every other row and workload against Embree's single-ray row.
        // `ratio_to_embree_kernel` names the Embree row each ratio divides by.
        if (embree_single) {
            std::size_t e_single = systems.size(), e_packet = systems.size();
            for (std::size_t k = 0; k < systems.size(); ++k) {
                if (systems[k].get() == embree_single) e_single = k;
                if (systems[k]->system == "embree" && systems[k]->kernel == "packet16") e_packet = k;
            }
            for (std::size_t k = 0; k < systems.size(); ++k) {
                if (systems[k]->system != "boxwood") continue;
                const bool packet_row = systems[k]->kernel.rfind("packet", 0) == 0;
                for (const auto& [name, value] : row_json[k]["mrays_per_s"].items()) {
                    std::size_t e = e_single;
                    if (packet_row && e_packet != systems.size() && row_json[e_packet]["mrays_per_s"].contains(name))
                        e = e_packet;
                    if (!row_json[e]["mrays_per_s"].contains(name)) continue;
                    row_json[k]["ratio_to_embree"][name] = value.get<double>() / row_json[e]["mrays_per_s"][name].get<double>();
                    row_json[k]["ratio_to_embree_kernel"][name] = systems[e]->kernel;
                }
            }
        }
        for (Json& j : row_json) results.push_back(std::move(j));
    }
    report["results"] = results;
    report["notes"] = notes;
    add_provenance(report);
    return report;
}

}  // namespace boxwood::bench
