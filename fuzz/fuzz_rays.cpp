// libFuzzer harness: a .rays file through read_rays, then every ray (arbitrary floats: NaN,
// inf, denormals, zero directions, tmin > tmax) through the BVH and brute force over a fixed
// small scene, which must agree exactly.
#include <vector>

#include "boxwood/core/error.h"
#include "boxwood/io/ray_file.h"
#include "fuzz_support.h"

namespace {

std::vector<boxwood::Triangle> fixed_scene() {
    std::vector<boxwood::Triangle> t;
    for (int i = 0; i < 64; ++i) {
        const float x = float(i % 4), y = float((i / 4) % 4), z = float(i / 16);
        t.push_back({{x, y, z}, {x + 1, y, z}, {x, y + 1, z + 0.5f}});
    }
    t.push_back({{-1e6f, -1e6f, 2}, {1e6f, -1e6f, 2}, {0, 1e6f, 2}});  // huge
    t.push_back({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}});                     // degenerate
    return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace boxwood;
    static const std::vector<Triangle> triangles = fixed_scene();
    static const auto bvh = build_accel(triangles, BuildOptions{});
    static const auto brute = [] {
        BuildOptions o;
        o.accel = "brute";
        return build_accel(triangles, o);
    }();
    const std::string path = fuzz::write_input("fuzz.rays", data, size);
    try {
        for (const Ray& ray : read_rays(path)) {
            const Hit a = bvh->intersect(ray), b = brute->intersect(ray);
            BOXWOOD_CHECK(a.prim == b.prim);
            if (a.is_hit()) BOXWOOD_CHECK(a.t == b.t && a.u == b.u && a.v == b.v);
            BOXWOOD_CHECK(bvh->occluded(ray) == brute->occluded(ray));
        }
    } catch (const Error&) {
        // A file whose size is not a multiple of 32 is bad input, reported as an Error.
    }
    return 0;
}
