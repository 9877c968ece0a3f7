#pragma once
/// Shared fixtures for the test suites: scene paths, synthetic scenes, the reference check.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/geometry/scene.h"

namespace boxwood::test {

/// True in the ASan + UBSan build (BOXWOOD_TEST_SANITIZED, tests/CMakeLists.txt). There the
/// suites run the same code paths on less data (fewer rays on the real scans, fewer
/// configurations of the costliest builds, smaller scenes), so the sanitizer pass fits the CI time.
#ifdef BOXWOOD_TEST_SANITIZED
inline constexpr bool sanitized_build = true;
#else
inline constexpr bool sanitized_build = false;
#endif

/// Path of a file in ../shared/scenes.
std::string scene_path(const std::string& name);
/// A fresh per-test temporary directory (created; under the build tree).
std::string temp_dir(const std::string& test_name);
/// Writes `text` to `path` (binary-exact).
void write_file(const std::string& path, const std::string& text);

/// Result of running the CLI: exit status and captured streams.
struct CliResult {
    int status = -1;
    std::string out, err;
};
/// Runs the boxwood CLI with `args` (a shell-quoted argument string).
CliResult run_cli(const std::string& args);

}  // namespace boxwood::test
