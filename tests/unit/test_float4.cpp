// simd::truncated_below (the binned SAH partition's side test) must agree with what the binning
// computes, to_clamped_int3 to [0, bins - 1], compared with a split bin in [1, bins - 1]: the same
// side for every primitive, or the partition and the bins would disagree. Checked on random bit
// patterns (NaN, inf, huge and subnormal lanes among them) and values near the integers.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "boxwood/core/simd/float4.h"

namespace boxwood::simd {
namespace {

void expect_agrees(Float4 a, int bins) {
    int clamped[3];
    to_clamped_int3(a, 0, bins - 1, clamped);
    for (int bound = 1; bound < bins; ++bound) {
        const unsigned mask = truncated_below(a, bound);
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ((mask >> k) & 1u, unsigned(clamped[k] < bound))
                << "lane " << k << " = " << a[k] << ", bound " << bound << ", bins " << bins;
    }
}

TEST(Float4, TruncatedBelowAgreesWithTheClampedBins) {
    std::mt19937 rng(21);
    std::uniform_int_distribution<std::uint32_t> bits;
    std::uniform_real_distribution<float> near(-3.0f, 40.0f);
    const float inf = std::numeric_limits<float>::infinity();
    const float special[] = {0.0f, -0.0f, 0.999999f, 1.0f, 31.0f, 31.99f, 32.0f, -1.0f, -0.5f, 3e9f, -3e9f,
                             2147483520.0f, 2147483648.0f, inf, -inf, std::numeric_limits<float>::quiet_NaN(),
                             std::numeric_limits<float>::denorm_min()};
    for (const float x : special)
        for (const int bins : {4, 7, 32, 256}) expect_agrees(Float4(x, 1.5f, x, 0.0f), bins);
    for (int i = 0; i < 20000; ++i) {
        auto pick = [&] { return i % 2 ? std::bit_cast<float>(bits(rng)) : near(rng); };
        const Float4 a(pick(), pick(), pick(), 0.0f);
        expect_agrees(a, i % 3 == 0 ? 32 : i % 3 == 1 ? 5 : 256);
    }
}

}  // namespace
}  // namespace boxwood::simd
