// simd::truncated_below (the binned SAH partition's side test) must agree with what the binning
// computes, to_clamped_int3 to [0, bins - 1], compared with a split bin in [1, bins - 1]: the same
// side for every primitive, or the partition and the bins would disagree. Checked on random bit
// patterns (NaN, inf, huge and subnormal lanes among them) and values near the integers.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "boxwood/core/simd/float4.h"

#if defined(BOXWOOD_TEST_SCALAR_FLOAT4) && defined(BOXWOOD_FLOAT4_SSE)
#error "test_float4_scalar must compile Float4's scalar fallback (SSE4.1 is still on)"
#endif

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

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

TEST(Float4, LaneOperationsAsDocumented) {
    // What the sbvh's SIMD boxes rely on to give BBox's bounds bit for bit: min and max return
    // their second operand on ties and with a NaN (SSE's rule, which the scalar fallback copies),
    // masks from ordered compares, select by mask, one lane's mask, and the empty-box test on
    // lanes 0-2 only.
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    const Float4 a(0.0f, -0.0f, nan, 1.0f), b(-0.0f, 0.0f, 2.0f, nan);
    const Float4 lo = min(a, b), hi = max(a, b);
    EXPECT_TRUE(same_bits(lo[0], -0.0f) && same_bits(lo[1], 0.0f) && lo[2] == 2.0f && std::isnan(lo[3]));
    EXPECT_TRUE(same_bits(hi[0], -0.0f) && same_bits(hi[1], 0.0f) && hi[2] == 2.0f && std::isnan(hi[3]));
    EXPECT_EQ(min(Float4(1, 5, -3, 0), Float4(2, 4, -4, 0))[2], -4.0f);
    EXPECT_EQ(max(Float4(1, 5, -3, 0), Float4(2, 4, -4, 0))[1], 5.0f);
    const Float4 x = abs(Float4(-2.0f, -0.0f, -inf, nan));
    EXPECT_TRUE(x[0] == 2.0f && same_bits(x[1], 0.0f) && x[2] == inf && std::isnan(x[3]));
    const Float4 fin = finite(Float4(1e38f, -inf, nan, -1e-40f));
    const Float4 ge = greater_equal(Float4(1, 1, nan, 0), Float4(1, 2, 0, -1));
    const Float4 le = less_equal(Float4(1, 3, nan, 0), Float4(1, 2, 0, -1));
    const Float4 one(1.0f), two(2.0f);
    auto picks = [&](Float4 mask) {
        const Float4 r = select(mask, one, two);
        return std::array<bool, 4>{r[0] == 1.0f, r[1] == 1.0f, r[2] == 1.0f, r[3] == 1.0f};
    };
    EXPECT_EQ(picks(fin), (std::array<bool, 4>{true, false, false, true}));
    EXPECT_EQ(picks(ge), (std::array<bool, 4>{true, false, false, true}));
    EXPECT_EQ(picks(le), (std::array<bool, 4>{true, false, false, false}));
    EXPECT_EQ(picks(ge & fin), (std::array<bool, 4>{true, false, false, true}));
    for (int lane = 0; lane < 4; ++lane) {
        const auto p = picks(lane_mask(lane));
        for (int k = 0; k < 4; ++k) EXPECT_EQ(p[k], k == lane);
    }
    EXPECT_FALSE(any_greater3(Float4(1, 2, 3, 9), Float4(1, 2, 3, 0)));
    EXPECT_TRUE(any_greater3(Float4(1, 2, 3.5f, 0), Float4(1, 2, 3, 0)));
    EXPECT_FALSE(any_greater3(Float4(nan, 2, 3, 0), Float4(1, 2, 3, 0)));
}

TEST(Float4, HalfAreaIsTheScalarSumBitForBit) {
    // The SSE form multiplies d by (dy, dz, dx) in one go; it must round as the scalar
    // dx * dy + dy * dz + dz * dx does, in that order (the builders' split choices hang on it).
    std::mt19937 rng(22);
    std::uniform_int_distribution<std::uint32_t> bits;
    std::uniform_real_distribution<float> box(-10.0f, 10.0f);
    const float inf = std::numeric_limits<float>::infinity();
    const float special[] = {0.0f, -0.0f, 1e-30f, 3e38f, -3e38f, inf, -inf, std::numeric_limits<float>::denorm_min()};
    auto expect_scalar = [](const float lo[3], const float hi[3]) {
        const float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
        const float want = dx * dy + dy * dz + dz * dx;
        const float got = half_area(Float4(lo[0], lo[1], lo[2], 0.0f), Float4(hi[0], hi[1], hi[2], 0.0f));
        if (std::isnan(want)) EXPECT_TRUE(std::isnan(got));
        else EXPECT_EQ(std::bit_cast<std::uint32_t>(got), std::bit_cast<std::uint32_t>(want))
            << "d = " << dx << ", " << dy << ", " << dz;
    };
    for (int i = 0; i < 50000; ++i) {
        float lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            auto pick = [&] {
                if (i % 3 == 0) return std::bit_cast<float>(bits(rng));
                if (i % 3 == 1) return special[bits(rng) % std::size(special)];
                return box(rng);
            };
            lo[a] = pick(), hi[a] = pick();
        }
        expect_scalar(lo, hi);
    }
    const float lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};  // the empty box: +inf
    expect_scalar(lo, hi);
    EXPECT_EQ(half_area(Float4(inf), Float4(-inf)), inf);
}

}  // namespace
}  // namespace boxwood::simd
