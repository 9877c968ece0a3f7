// Atomic outputs: boxwood killed with SIGKILL at any moment of a render or a raycast never
// leaves a truncated file under the final name. The name holds either the previous complete
// file or the new complete one (both runs are deterministic, so "complete" is checked byte for
// byte), and nothing but hidden temporary files is left beside it.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.h"

namespace boxwood {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Starts the CLI with `args` (stdout and stderr to /dev/null); returns its pid.
pid_t spawn_cli(const std::vector<std::string>& args) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        std::vector<char*> argv;
        argv.push_back(const_cast<char*>(BOXWOOD_CLI));
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        std::freopen("/dev/null", "w", stdout);
        std::freopen("/dev/null", "w", stderr);
        ::execv(BOXWOOD_CLI, argv.data());
        ::_exit(127);
    }
    return pid;
}

/// Runs to completion; returns the wall time, or a negative value if the run failed.
double run_to_end(const std::vector<std::string>& args) {
    const auto start = Clock::now();
    int status = 0;
    ::waitpid(spawn_cli(args), &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1.0;
    return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Kills runs of `args` (which write `out`) at delays spread over and past a full run's
/// duration, checking after each that `out` is byte-identical to `previous` or to `complete`.
void check_kills_leave_whole_files(const std::vector<std::string>& args, const std::string& out,
                                   const std::string& previous, const std::string& complete,
                                   double full_seconds) {
    const fs::path dir = fs::path(out).parent_path();
    const std::string name = fs::path(out).filename().string();
    int killed_early = 0, finished = 0;
    // Fewer kills under sanitizers, where each run is several times longer (the delays still
    // spread over the whole run).
    const int trials = test::sanitized_build ? 8 : 14;
    for (int k = 0; k < trials; ++k) {
        test::write_file(out, previous);
        const double delay = full_seconds * 1.2 * k / (trials - 1);
        const pid_t pid = spawn_cli(args);
        std::this_thread::sleep_for(std::chrono::duration<double>(delay));
        ::kill(pid, SIGKILL);
        int status = 0;
        ::waitpid(pid, &status, 0);
        if (WIFSIGNALED(status)) ++killed_early; else ++finished;
        const std::string now = test::read_bytes(out);
        EXPECT_TRUE(now == previous || now == complete)
            << "after a kill at " << delay << " s, " << out << " holds " << now.size()
            << " bytes: neither the previous file (" << previous.size() << ") nor the complete one ("
            << complete.size() << ")";
        for (const auto& entry : fs::directory_iterator(dir)) {
            const std::string other = entry.path().filename().string();
            if (other == name || other.rfind("." + name + ".boxwood-tmp.", 0) == 0) continue;
            ADD_FAILURE() << "unexpected file left beside the output: " << other;
        }
    }
    // The test proves something only if some runs really died mid-way.
    EXPECT_GE(killed_early, 3) << "no run was killed before it finished; the scene is too small";
    EXPECT_GE(finished + killed_early, trials);
}

TEST(CliAtomicOutputs, KilledRenderNeverLeavesATruncatedImage) {
    const std::string dir = test::temp_dir("atomic_render");
    const std::string out = dir + "/image.png";
    auto args = [&](const char* seed) {
        return std::vector<std::string>{"render", "-o", out, "--width", "200", "--height", "150",
                                        "--spp", "2", "--seed", seed, "--threads", "1", "--quiet"};
    };
    ASSERT_GT(run_to_end(args("7")), 0.0);
    const std::string previous = test::read_bytes(out);
    const double full = run_to_end(args("8"));
    ASSERT_GT(full, 0.0);
    const std::string complete = test::read_bytes(out);
    ASSERT_GT(previous.size(), 1000u);
    ASSERT_NE(previous, complete);
    fs::remove_all(dir), fs::create_directories(dir);
    check_kills_leave_whole_files(args("8"), out, previous, complete, full);
}

TEST(CliAtomicOutputs, KilledRaycastNeverLeavesATruncatedHitsFile) {
    const std::string dir = test::temp_dir("atomic_raycast");
    const std::string rays = dir + "/camera.rays", out = dir + "/out.hits";
    test::write_rays_file(rays, test::camera_rays({-0.0169f, 0.13f, 0.26f}, {-0.0169f, 0.105f, -0.0016f},
                                                  {0, 1, 0}, 40.0f, 640, 480));
    const std::vector<std::string> args{"raycast", test::scene_path("stanford_bunny.obj"), "--rays", rays,
                                        "--out", out, "--threads", "1", "--quiet"};
    const double full = run_to_end(args);
    ASSERT_GT(full, 0.0);
    const std::string complete = test::read_bytes(out);
    ASSERT_EQ(complete.size(), 640u * 480u * 16u);
    const std::string previous(1000 * 16, '\x01');  // an earlier, different hits file
    fs::remove(out);
    // Only the output and the rays may be in the folder: move the rays out of the way.
    const std::string rays_elsewhere = test::temp_dir("atomic_raycast_rays") + "/camera.rays";
    fs::rename(rays, rays_elsewhere);
    std::vector<std::string> moved = args;
    moved[3] = rays_elsewhere;
    check_kills_leave_whole_files(moved, out, previous, complete, full);
}

}  // namespace
}  // namespace boxwood
