#pragma once
/// \file bench_harness.h
/// The side-by-side benchmark behind `boxwood bench`: deterministic workloads (primary, diffuse,
/// shadow rays, or a ray file), boxwood's structures and Embree built from the same triangles,
/// every system checked against brute force before it is timed, then timed with interleaved
/// repetitions on 1 and on all threads. The result is one JSON object (DESIGN.md s.5) that the
/// table printer and the plot script read.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "boxwood/accel/accel.h"
#include "boxwood/io/import.h"
#include "boxwood/core/vec3.h"

namespace boxwood::bench {

/// Which boxwood traversal variants get rows besides the fast kernel of every builder.
enum class Variants {
    all,              ///< every builder: fast + recursive kernel + each other order policy
    default_builder,  ///< fast for every builder; variants only for the default builder
    none,             ///< the fast kernel only
};

/// Everything `boxwood bench` was asked to do. Defaults are the documented ones.
struct BenchConfig {
    std::string scene;                       ///< path; empty with synthetic == 0: built-in scene
    std::uint64_t synthetic = 0;             ///< > 0: N random triangles instead of a scene
    std::vector<std::string> accels{"bvh"};  ///< brute | bvh (names already validated)
    std::vector<std::string> builders{"binned-sah"};
    Variants variants = Variants::all;
    BuildOptions base;                       ///< leaf size, bins, SAH costs, triangle test
    bool vs_embree = false;
    std::vector<int> threads;                ///< thread counts to run, each >= 1
    ImportLimits limits;                     ///< --max-triangles for the scene
    std::string rays_file;                   ///< non-empty: time this file (workload `file`)
    bool any_hit = false;                    ///< with rays_file: occlusion instead of closest hit
    int width = 1024, height = 1024;
    int reps = 5;                            ///< timed repetitions after the warm-up
    double warmup_seconds = 0.2;             ///< warm-up: at least one pass and this long per row
    std::uint64_t seed = 1;                  ///< diffuse directions
    bool build_only = false;                 ///< skip tracing: build ms, SAH cost, bytes only
    // Camera: explicit (all four set), else cameras.json next to the scene, else the glTF
    // camera, else a framing of the bounds.
    std::optional<Vec3> eye, target, up;
    std::optional<float> fov_deg;
    std::string cameras_file;                ///< empty: look for cameras.json beside the scene
    std::optional<Vec3> light;               ///< shadow light; default: see light_rule()
    std::uint64_t check_rays = 1000;         ///< brute-force check sample per workload (at most)
    std::uint64_t brute_budget = 10'000'000; ///< triangle tests per timed brute-force pass
    bool quiet = false;                      ///< no progress on stderr
};

/// Runs the whole benchmark and returns the report (see docs/performance.md for the fields).
/// Progress goes to stderr. Throws boxwood::Error subclasses on bad input.
nlohmann::ordered_json run_bench(const BenchConfig& config);

/// Prints the report as readable tables on stdout.
void print_table(const nlohmann::ordered_json& report);

/// True when this build can compare against Embree.
bool embree_available();

/// The shadow workload's light position rule, in words (also written into the report).
std::string light_rule();

}  // namespace boxwood::bench
