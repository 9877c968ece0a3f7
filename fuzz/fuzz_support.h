#pragma once
/// Shared pieces of the libFuzzer harnesses: boxwood's loaders take paths, so each input is
/// written to a file in a private folder first; and a loaded scene is pushed through the BVH
/// so that hostile geometry also reaches the builders and the traversal.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <streambuf>
#include <string>

#include "boxwood/accel/accel.h"
#include "boxwood/core/check.h"
#include "boxwood/geometry/scene.h"

namespace boxwood::fuzz {

/// A stream buffer that drops what it is given.
struct DiscardBuffer : std::streambuf {
    int overflow(int c) override { return traits_type::not_eof(c); }
    std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

/// The loaders' warnings on std::cerr (a missing material library, skipped faces) are dropped:
/// they are still formatted, so that code is fuzzed too, but a 2-hour obj run wrote 600 MB of
/// them into its log. libFuzzer and the sanitizers report on the C stderr, which stays.
[[maybe_unused]] static const bool cerr_discarded = [] {
    std::cerr.rdbuf(new DiscardBuffer);  // never destroyed: std::cerr is flushed at the very end
    return true;
}();

/// A folder private to this process (under $TMPDIR or /tmp), created once.
inline const std::filesystem::path& work_dir() {
    static const std::filesystem::path dir = [] {
        const char* tmp = std::getenv("TMPDIR");
        std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                                  ("boxwood-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

/// Writes `size` bytes to work_dir()/name and returns the path.
inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
    const std::string path = (work_dir() / name).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    return path;
}

/// Builds the default BVH over a small scene and checks a few rays against brute force: a
/// disagreement or a crash on hostile geometry is a bug, not bad input.
inline void trace_small_scene(const Scene& scene) {
    if (scene.triangle_count() > 2000) return;  // keep executions fast
    const std::vector<Triangle> triangles = scene.triangles();
    BuildOptions bvh_options;
    bvh_options.builder = "sweep-sah";  // serial: no thread pool start-up per input
    const auto bvh = build_accel(triangles, bvh_options);
    BuildOptions brute_options;
    brute_options.accel = "brute";
    const auto brute = build_accel(triangles, brute_options);
    const BBox box = scene.bounds();
    const Vec3 center = (box.lo + box.hi) * 0.5f;
    for (int i = 0; i < 8; ++i) {
        const Vec3 dir{float((i & 1) ? 1 : -1), float((i & 2) ? 0.5f : -0.7f), float((i & 4) ? 0.3f : -1)};
        const Ray ray{center - dir * 2.0f, 0.0f, dir, infinity};
        const Hit a = bvh->intersect(ray), b = brute->intersect(ray);
        BOXWOOD_CHECK(a.prim == b.prim && (!a.is_hit() || a.t == b.t));
        BOXWOOD_CHECK(bvh->occluded(ray) == brute->occluded(ray));
    }
}

}  // namespace boxwood::fuzz
