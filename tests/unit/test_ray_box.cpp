// RayBoxPrecomp's SSE2 set-up (one division for the three axes, the overflow clamp as a mask)
// must give bit for bit what the readable per-axis definition gives, for both ray halves, on
// the directions that matter: signed zeros, denormals (whose reciprocal overflows), huge and
// tiny components, infinities, NaN and random ones. Lane 3 is a by-product nobody reads.
// direction_octant(), taken on the direction's sign bits, must give the same octant.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "traverse/ray_box.h"

namespace boxwood::bvh {
namespace {

std::vector<float> nasty_components() {
    const float inf = std::numeric_limits<float>::infinity();
    const float fmax = std::numeric_limits<float>::max();
    const float denorm_min = std::numeric_limits<float>::denorm_min();
    std::vector<float> base = {0.0f,      1.0f,      0.5f,        1e-3f,       0x1p-126f, 0x1p-127f, 0x1p-128f,
                               0x1p-129f, 0x1p-140f, denorm_min,  3e-39f,      1e-38f,    1e20f,     1e38f,
                               fmax,      inf,       0.70710678f, 0x1.fffffep-1f};
    std::vector<float> out;
    for (float v : base) {
        out.push_back(v);
        out.push_back(-v);
    }
    out.push_back(std::numeric_limits<float>::quiet_NaN());
    out.push_back(-std::numeric_limits<float>::quiet_NaN());
    return out;
}

#if defined(__SSE2__)
void expect_same(const Ray& ray, RayHalf half) {
    // Both start from a NaN ray's set-up, so a field one set-up forgets to write shows.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const Ray poison{{nan, nan, nan}, nan, {nan, nan, nan}, nan};
    RayBoxPrecomp simd(poison), reference(poison);
    simd.set_sse2(ray, half);
    reference.set_scalar(ray, half);
    for (int a = 0; a < 3; ++a) {
        SCOPED_TRACE(::testing::Message() << "axis " << a << " dir " << ray.dir[a] << " (0x" << std::hex
                                          << std::bit_cast<std::uint32_t>(ray.dir[a]) << ")"
                                          << (half == RayHalf::forward ? " forward" : " backward"));
        EXPECT_EQ(std::bit_cast<std::uint32_t>(simd.org[a]), std::bit_cast<std::uint32_t>(reference.org[a]));
        EXPECT_EQ(std::bit_cast<std::uint32_t>(simd.inv_dir_near[a]),
                  std::bit_cast<std::uint32_t>(reference.inv_dir_near[a]));
        EXPECT_EQ(std::bit_cast<std::uint32_t>(simd.inv_dir_far[a]),
                  std::bit_cast<std::uint32_t>(reference.inv_dir_far[a]));
        EXPECT_EQ(simd.negative[a], reference.negative[a]);
    }
    EXPECT_EQ(simd.octant(), reference.octant());
    // The wide kernels' dispatch reads the octant off the direction's sign bits (no NaN there:
    // such rays are rejected first).
    if (!std::isnan(ray.dir.x) && !std::isnan(ray.dir.y) && !std::isnan(ray.dir.z)) {
        EXPECT_EQ(direction_octant(ray), reference.octant());
        EXPECT_EQ(direction_octant_scalar(ray), reference.octant());
    }
}

TEST(RayBoxPrecomp, Sse2SetUpMatchesScalarDefinitionOnNastyDirections) {
    const std::vector<float> comps = nasty_components();
    // Each component on each axis, with the other axes walking the list too (not only equal
    // axes), both halves, and tmin/tmax in lanes 3 that must not leak into lanes 0-2.
    for (std::size_t i = 0; i < comps.size(); ++i)
        for (int a = 0; a < 3; ++a)
            for (RayHalf half : {RayHalf::forward, RayHalf::backward}) {
                Ray ray;
                ray.org = {1.5f, -2.0f, 1e30f};
                ray.tmin = (i % 2) ? -1.0f : 0.0f;
                ray.tmax = (i % 3) ? std::numeric_limits<float>::infinity() : 0.0f;
                ray.dir = {comps[(i + 1) % comps.size()], comps[(i + 7) % comps.size()],
                           comps[(i + 13) % comps.size()]};
                ray.dir[a] = comps[i];
                expect_same(ray, half);
            }
}

TEST(RayBoxPrecomp, Sse2SetUpMatchesScalarDefinitionOnRandomDirections) {
    std::mt19937 rng(20261222);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    std::uniform_int_distribution<std::uint32_t> bits;
    for (int i = 0; i < 20000; ++i) {
        Ray ray;
        ray.org = {unit(rng) * 10.0f, unit(rng) * 10.0f, unit(rng) * 10.0f};
        if (i % 2) {
            ray.dir = {unit(rng), unit(rng), unit(rng)};
        } else {
            // Any float bit pattern: every exponent, denormals, infinities and NaNs.
            ray.dir = {std::bit_cast<float>(bits(rng)), std::bit_cast<float>(bits(rng)), std::bit_cast<float>(bits(rng))};
        }
        expect_same(ray, i % 4 < 2 ? RayHalf::forward : RayHalf::backward);
        if (HasFailure()) break;
    }
}

#endif  // __SSE2__

TEST(RayBoxPrecomp, ConstructorFollowsTheDefinitionAndTheClampStaysFinite) {
    // What the slab test relies on: a denormal component's reciprocal overflows, and the
    // shrunk (entry) reciprocal is finite and the enlarged (exit) one infinite, each with the
    // direction's sign; a zero component gives +-inf in both, the sign of the zero.
    Ray ray;
    ray.org = {0.0f, 0.0f, 0.0f};
    ray.dir = {0x1p-140f, -0x1p-140f, -0.0f};
    const RayBoxPrecomp box(ray);
    EXPECT_TRUE(std::isfinite(box.inv_dir_near[0]));
    EXPECT_GT(box.inv_dir_near[0], 0.0f);
    EXPECT_EQ(box.inv_dir_far[0], std::numeric_limits<float>::infinity());
    EXPECT_TRUE(std::isfinite(box.inv_dir_near[1]));
    EXPECT_LT(box.inv_dir_near[1], 0.0f);
    EXPECT_EQ(box.inv_dir_far[1], -std::numeric_limits<float>::infinity());
    EXPECT_EQ(box.inv_dir_near[2], -std::numeric_limits<float>::infinity());
    EXPECT_EQ(box.inv_dir_far[2], -std::numeric_limits<float>::infinity());
    EXPECT_EQ(box.octant(), 0b110u);
}

}  // namespace
}  // namespace boxwood::bvh
