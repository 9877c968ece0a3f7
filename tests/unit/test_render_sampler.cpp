// Samplers: range, stratification, (0,m,2)-nets, definitions, determinism, decorrelation.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "boxwood/render/sampler/sampler.h"

namespace boxwood::render {
namespace {

std::vector<Vec2f> points(Sampler& s, std::uint32_t x, std::uint32_t y, std::uint32_t dim) {
    std::vector<Vec2f> out;
    for (int i = 0; i < s.samples_per_pixel(); ++i) {
        s.start(x, y, std::uint32_t(i));
        out.push_back(s.sample_2d(dim));
    }
    return out;
}

double frac(double v) { return v - std::floor(v); }
double circular_diff(double a, double b) {
    const double d = std::fabs(a - b);
    return std::min(d, 1.0 - d);
}

TEST(Sampler, EverySamplerStaysInUnitSquare) {
    for (const auto& name : sampler_names())
        for (RngKind rng : {RngKind::counter, RngKind::pcg, RngKind::mt19937}) {
            auto s = make_sampler(parse_sampler_kind(name), 37, 7, rng);
            for (std::uint32_t p = 0; p < 20; ++p)
                for (int i = 0; i < s->samples_per_pixel(); ++i) {
                    s->start(p, 3 * p, std::uint32_t(i));
                    for (int d = 0; d < 12; ++d) {
                        const Vec2f v = s->next_2d();
                        ASSERT_TRUE(v.x >= 0.0f && v.x < 1.0f && v.y >= 0.0f && v.y < 1.0f) << name << " pixel " << p;
                    }
                }
        }
}

TEST(Sampler, SppRoundingRules) {
    EXPECT_EQ(effective_spp(SamplerKind::stratified, 10), 16);
    EXPECT_EQ(effective_spp(SamplerKind::uniform, 16), 16);
    EXPECT_EQ(effective_spp(SamplerKind::uniform, 2), 4);
    EXPECT_EQ(effective_spp(SamplerKind::sobol, 10), 16);
    EXPECT_EQ(effective_spp(SamplerKind::sobol, 64), 64);
    for (SamplerKind k : {SamplerKind::random, SamplerKind::halton, SamplerKind::hammersley, SamplerKind::r2})
        EXPECT_EQ(effective_spp(k, 10), 10);
}

TEST(Sampler, StratifiedAndUniformPutOnePointPerCell) {
    for (SamplerKind kind : {SamplerKind::stratified, SamplerKind::uniform}) {
        auto s = make_sampler(kind, 16, 3);
        for (std::uint32_t dim = 0; dim < 5; ++dim) {
            std::set<int> cells;
            for (const Vec2f& v : points(*s, 5, 9, dim)) cells.insert(int(v.x * 4) + 4 * int(v.y * 4));
            EXPECT_EQ(cells.size(), 16u) << to_string(kind) << " dimension " << dim;
        }
    }
    // uniform's pixel dimension is the grid of cell centres.
    auto u = make_sampler(SamplerKind::uniform, 9, 3);
    for (const Vec2f& v : points(*u, 1, 2, 0)) {
        EXPECT_NEAR(frac(v.x * 3), 0.5, 1e-6);
        EXPECT_NEAR(frac(v.y * 3), 0.5, 1e-6);
    }
}

/// One point in every elementary interval [a/2^i, (a+1)/2^i) x [b/2^j, (b+1)/2^j), i + j = m.
bool is_0m2_net(const std::vector<Vec2f>& pts, int m) {
    for (int i = 0; i <= m; ++i) {
        const int j = m - i;
        std::set<std::pair<int, int>> boxes;
        for (const Vec2f& p : pts) boxes.insert({int(std::ldexp(p.x, i)), int(std::ldexp(p.y, j))});
        if (boxes.size() != pts.size()) return false;
    }
    return true;
}

TEST(Sampler, HammersleyAndSobolAreZeroM2Nets) {
    for (int m : {4, 6, 8}) {
        for (SamplerKind kind : {SamplerKind::hammersley, SamplerKind::sobol}) {
            auto s = make_sampler(kind, 1 << m, 11);
            for (std::uint32_t pixel = 0; pixel < 4; ++pixel)
                EXPECT_TRUE(is_0m2_net(points(*s, pixel, 2 * pixel, 0), m)) << to_string(kind) << " m=" << m;
        }
        // Sobol's padded dimensions are Owen-scrambled shuffles of the same net.
        auto s = make_sampler(SamplerKind::sobol, 1 << m, 11);
        for (std::uint32_t dim = 1; dim < 6; ++dim) EXPECT_TRUE(is_0m2_net(points(*s, 3, 4, dim), m)) << dim;
    }
    // A random point set of 64 is (almost surely) not a net: the test can fail.
    auto r = make_sampler(SamplerKind::random, 64, 11);
    EXPECT_FALSE(is_0m2_net(points(*r, 0, 0, 0), 6));
}

TEST(Sampler, HaltonMatchesItsDefinitionUpToTheShift) {
    auto s = make_sampler(SamplerKind::halton, 50, 5);
    const auto p = points(*s, 7, 8, 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_NEAR(circular_diff(frac(double(p[i].x) - p[0].x), detail::radical_inverse(2, i)), 0.0, 1e-6) << i;
        EXPECT_NEAR(circular_diff(frac(double(p[i].y) - p[0].y), detail::radical_inverse(3, i)), 0.0, 1e-6) << i;
    }
    EXPECT_DOUBLE_EQ(detail::radical_inverse(2, 1), 0.5);
    EXPECT_DOUBLE_EQ(detail::radical_inverse(2, 6), 0.375);  // 110b -> 0.011b
    EXPECT_NEAR(detail::radical_inverse(3, 5), 2.0 / 3.0 + 1.0 / 9.0, 1e-12);  // 12 (base 3) -> 0.21
}

TEST(Sampler, R2MatchesItsDefinitionUpToTheShift) {
    auto s = make_sampler(SamplerKind::r2, 50, 5);
    const auto p = points(*s, 7, 8, 0);
    const double g = 1.32471795724474602596;  // plastic number: g^3 = g + 1
    EXPECT_NEAR(g * g * g, g + 1.0, 1e-12);
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_NEAR(circular_diff(frac(double(p[i].x) - p[0].x), frac(double(i) / g)), 0.0, 1e-6) << i;
        EXPECT_NEAR(circular_diff(frac(double(p[i].y) - p[0].y), frac(double(i) / (g * g))), 0.0, 1e-6) << i;
    }
}

TEST(Sampler, SameArgumentsGiveTheSameValues) {
    for (const auto& name : sampler_names()) {
        auto a = make_sampler(parse_sampler_kind(name), 16, 42);
        auto b = a->clone();
        // Visit (pixel, index, dimension) in another order: the value does not change.
        a->start(4, 5, 3);
        const Vec2f v0 = a->sample_2d(2);
        b->start(9, 9, 0);
        (void)b->sample_2d(0);
        b->start(4, 5, 3);
        const Vec2f v1 = b->sample_2d(2);
        EXPECT_EQ(v0.x, v1.x) << name;
        EXPECT_EQ(v0.y, v1.y) << name;
        // A different seed changes it.
        auto c = make_sampler(parse_sampler_kind(name), 16, 43);
        c->start(4, 5, 3);
        const Vec2f v2 = c->sample_2d(2);
        EXPECT_TRUE(v2.x != v0.x || v2.y != v0.y) << name;
    }
    for (RngKind rng : {RngKind::pcg, RngKind::mt19937}) {
        auto a = make_sampler(SamplerKind::random, 4, 42, rng);
        std::vector<float> first, second;
        for (int pass = 0; pass < 2; ++pass)
            for (std::uint32_t i = 0; i < 4; ++i) {
                a->start(3, 1, i);
                (pass ? second : first).push_back(a->next_2d().x);
                (pass ? second : first).push_back(a->next_1d());
            }
        EXPECT_EQ(first, second);
    }
}

TEST(Sampler, DimensionsAreDecorrelated) {
    for (const auto& name : sampler_names()) {
        auto s = make_sampler(parse_sampler_kind(name), 16, 1);
        const auto d0 = points(*s, 2, 2, 0), d1 = points(*s, 2, 2, 1), d2 = points(*s, 2, 2, 2);
        int same01 = 0, same12 = 0;
        for (std::size_t i = 0; i < d0.size(); ++i) {
            same01 += d0[i].x == d1[i].x && d0[i].y == d1[i].y;
            same12 += d1[i].x == d2[i].x && d1[i].y == d2[i].y;
        }
        EXPECT_LT(same01, 2) << name;
        EXPECT_LT(same12, 2) << name;
        // Neighbouring pixels do not share the pattern either.
        const auto q0 = points(*s, 3, 2, 0);
        int same = 0;
        for (std::size_t i = 0; i < d0.size(); ++i) same += d0[i].x == q0[i].x && d0[i].y == q0[i].y;
        if (name != "uniform") {
            EXPECT_LT(same, 2) << name;
        }
    }
}

TEST(Sampler, PermuteIsAPermutation) {
    for (std::uint32_t n : {1u, 5u, 16u, 100u}) {
        std::set<std::uint32_t> seen;
        for (std::uint32_t i = 0; i < n; ++i) seen.insert(detail::permute(i, n, 1234));
        EXPECT_EQ(seen.size(), n);
        EXPECT_LT(*seen.rbegin(), n);
    }
}

TEST(Sampler, UnknownNamesAreRejected) {
    EXPECT_THROW(parse_sampler_kind("blue-noise"), std::exception);
    EXPECT_THROW(parse_rng_kind("xorshift"), std::exception);
}

}  // namespace
}  // namespace boxwood::render
