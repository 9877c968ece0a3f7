// The sampling lab (render/analysis/convergence.h): exact pixel integrals of the patterns,
// unbiased estimators over many seeds, seeds that really change the patterns, the log-log fit
// and its interval, the measured slopes (random -1, stratified and sobol steeper on a smooth
// target), and argument checks.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "boxwood/core/error.h"
#include "boxwood/render/analysis/convergence.h"

namespace boxwood::render::analysis {
namespace {

/// Midpoint rule on an n x n grid over pixel (px, py): an independent check of pixel_integral.
double midpoint(const Pattern& p, int px, int py, int n) {
    double sum = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) sum += p.value(px + (i + 0.5) / n, py + (j + 0.5) / n);
    return sum / (double(n) * n);
}

TEST(Convergence, PixelIntegralsMatchAFineMidpointRule) {
    for (const std::string& name : pattern_names()) {
        const Pattern p(parse_pattern_kind(name), 48, 40);
        // Edges make the midpoint rule converge like 1/n; the smooth ones like 1/n^2.
        const double tolerance = name == "edge" ? 4.0 / 256 : 1e-4;
        for (int py : {0, 7, 19, 39})
            for (int px : {0, 5, 13, 24, 31, 40, 47}) {
                const double exact = p.pixel_integral(px, py);
                ASSERT_GE(exact, -1e-12) << name;
                ASSERT_LE(exact, 1.0 + 1e-12) << name;
                EXPECT_NEAR(exact, midpoint(p, px, py, 256), tolerance) << name << " pixel " << px << "," << py;
            }
    }
}

TEST(Convergence, EdgeAreaIsExact) {
    const Pattern p(PatternKind::edge, 32, 32);
    int partial = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const double a = p.pixel_integral(x, y);
            if (a > 1e-9 && a < 1 - 1e-9) {
                ++partial;
                EXPECT_NEAR(a, midpoint(p, x, y, 512), 2.0 / 512);
            }
        }
    // A straight edge 0.3 rad off the vertical crosses about 32 * (1 + tan 0.3) pixels.
    EXPECT_GT(partial, 32);
    EXPECT_LT(partial, 60);
}

TEST(Convergence, SeedsChangeEveryRandomisedPattern) {
    // The variance across trials is only meaningful if a new seed gives new points. uniform is
    // the pixel-centre grid on purpose (deterministic); the six others must all move.
    for (const std::string& name : sampler_names()) {
        const SamplerKind kind = parse_sampler_kind(name);
        auto a = make_sampler(kind, 16, 1), b = make_sampler(kind, 16, 2);
        int same_x = 0, same_y = 0;
        for (std::uint32_t i = 0; i < 16; ++i) {
            a->start(3, 4, i);
            b->start(3, 4, i);
            const Vec2f pa = a->next_2d(), pb = b->next_2d();
            same_x += pa.x == pb.x;
            same_y += pa.y == pb.y;
        }
        if (kind == SamplerKind::uniform) {
            EXPECT_EQ(same_x, 16);
            EXPECT_EQ(same_y, 16);
        } else {
            EXPECT_LT(same_x, 2) << name;
            EXPECT_LT(same_y, 2) << name;
        }
    }
}

TEST(Convergence, EstimatorsAreUnbiasedOverManySeeds) {
    // Known integrals: the exact area under the edge and the Gauss-Legendre integral of the
    // smooth gradient. For each randomised sampler, 400 seeds at 4 spp: the mean over seeds of
    // every pixel estimate must sit within its confidence bound of the exact value.
    constexpr int trials = 400, w = 12, h = 12;
    for (PatternKind pattern : {PatternKind::edge, PatternKind::gradient}) {
        const Pattern p(pattern, w, h);
        const std::vector<double> ref = p.reference();
        const TrialRenderer render = pattern_trials(p, 1);
        for (const std::string& name : sampler_names()) {
            const SamplerKind kind = parse_sampler_kind(name);
            std::vector<double> sum(ref.size()), sum_sq(ref.size());
            std::vector<float> out(ref.size());
            for (int t = 0; t < trials; ++t) {
                render(kind, effective_spp(kind, 4), 1000 + std::uint64_t(t), out);
                for (std::size_t i = 0; i < out.size(); ++i) {
                    const double e = out[i] - ref[i];
                    sum[i] += e;
                    sum_sq[i] += e * e;
                }
            }
            double total_error = 0, total_var = 0;
            int outliers = 0;
            for (std::size_t i = 0; i < ref.size(); ++i) {
                const double mean = sum[i] / trials, var = std::max(0.0, sum_sq[i] / trials - mean * mean);
                total_error += mean;
                total_var += var / trials;
                if (var > 0 && std::abs(mean) > 4.0 * std::sqrt(var / trials)) ++outliers;
                if (kind == SamplerKind::uniform) {
                    // A fixed 2x2 grid is a quadrature rule, not an unbiased estimator: its error
                    // is the same every trial, and bounded by the rule (4 points, values in [0,1]).
                    EXPECT_LT(var, 1e-12);  // zero up to rounding
                    EXPECT_LE(std::abs(mean), pattern == PatternKind::edge ? 0.5 : 3e-3);
                }
            }
            if (kind == SamplerKind::uniform) continue;
            EXPECT_LE(outliers, 1) << name << " on " << to_string(pattern);
            // The image-mean error over all seeds and pixels: |z| < 4.
            EXPECT_LT(std::abs(total_error / ref.size()), 4.0 * std::sqrt(total_var) / ref.size())
                << name << " on " << to_string(pattern);
        }
    }
}

TEST(Convergence, FitRecoversAKnownLine) {
    const std::vector<double> x = {1, 4, 16, 64, 256};
    std::vector<double> y;
    for (double v : x) y.push_back(3.0 * std::pow(v, -1.5));
    const SlopeFit exact = fit_log_log(x, y);
    EXPECT_NEAR(exact.slope, -1.5, 1e-12);
    EXPECT_NEAR(exact.intercept, std::log(3.0), 1e-12);
    EXPECT_NEAR(exact.stderr_slope, 0.0, 1e-9);
    EXPECT_EQ(exact.points, 5);
    // Noisy: alternating +-10% residuals widen the interval around the same slope.
    std::vector<double> noisy = y;
    for (std::size_t i = 0; i < noisy.size(); ++i) noisy[i] *= i % 2 ? 1.1 : 0.9;
    const SlopeFit fit = fit_log_log(x, noisy);
    EXPECT_GT(fit.stderr_slope, 0.0);
    EXPECT_LT(fit.ci_low, fit.slope);
    EXPECT_GT(fit.ci_high, fit.slope);
    EXPECT_NEAR(fit.ci_high - fit.slope, student_t_975(3) * fit.stderr_slope, 1e-12);
    EXPECT_LT(fit.ci_low, -1.5);
    EXPECT_GT(fit.ci_high, -1.5);
    // Only points with x >= min_x and y > 0 count.
    EXPECT_EQ(fit_log_log(x, y, 16).points, 3);
    EXPECT_TRUE(std::isnan(fit_log_log(std::vector<double>{4}, std::vector<double>{1}).slope));
}

TEST(Convergence, StudentQuantiles) {
    EXPECT_NEAR(student_t_975(1), 12.706, 1e-3);
    EXPECT_NEAR(student_t_975(4), 2.776, 1e-3);
    EXPECT_NEAR(student_t_975(30), 2.042, 1e-3);
    EXPECT_NEAR(student_t_975(60), 2.000, 2e-3);
    EXPECT_NEAR(student_t_975(100000), 1.960, 1e-3);
    EXPECT_TRUE(std::isinf(student_t_975(0)));
}

ConvergenceResult measure(PatternKind pattern, std::vector<SamplerKind> samplers, int w = 24, int h = 24) {
    const Pattern p(pattern, w, h);
    ConvergenceOptions o;
    o.samplers = std::move(samplers);
    o.spp = {1, 4, 16, 64};
    o.trials = 16;
    o.seed = 7;
    o.region = {0, 0, w, h};
    return run_convergence(pattern_trials(p), p.reference(), w, h, o);
}

const SlopeFit& fit_of(const ConvergenceResult& r, SamplerKind kind) {
    for (const auto& [k, fit] : r.fits)
        if (k == kind) return fit;
    throw std::runtime_error("no fit");
}

TEST(Convergence, RandomSlopeIsMinusOneWithinItsInterval) {
    for (PatternKind pattern : {PatternKind::gradient, PatternKind::edge, PatternKind::zoneplate}) {
        const ConvergenceResult r = measure(pattern, {SamplerKind::random});
        const SlopeFit& fit = fit_of(r, SamplerKind::random);
        EXPECT_EQ(fit.points, 4);
        EXPECT_EQ(fit.quantity, "variance");
        EXPECT_LE(fit.ci_low, -1.0) << to_string(pattern);
        EXPECT_GE(fit.ci_high, -1.0) << to_string(pattern);
        EXPECT_LT(fit.ci_high - fit.ci_low, 0.3) << to_string(pattern);  // and the interval is tight
        // Random sampling is unbiased: MSE = variance up to the trial noise.
        for (const ConvergencePoint& p : r.points) EXPECT_NEAR(p.mse / p.variance, 1.0, 0.25);
    }
}

TEST(Convergence, StratifiedAndSobolAreSteeperOnASmoothTarget) {
    const ConvergenceResult r =
        measure(PatternKind::gradient, {SamplerKind::random, SamplerKind::stratified, SamplerKind::sobol});
    const double random = fit_of(r, SamplerKind::random).slope;
    const double stratified = fit_of(r, SamplerKind::stratified).slope;
    const double sobol = fit_of(r, SamplerKind::sobol).slope;
    EXPECT_NEAR(stratified, -2.0, 0.2);  // O(N^-1-2/d), d = 2
    EXPECT_LT(sobol, -2.7);              // Owen-scrambled nets: up to N^-3 (log factors)
    EXPECT_LT(stratified, random - 0.7);
    // On the edge, stratified is slower than on the smooth target (about N^-1.5).
    const ConvergenceResult e = measure(PatternKind::edge, {SamplerKind::stratified}, 32, 32);
    EXPECT_NEAR(fit_of(e, SamplerKind::stratified).slope, -1.5, 0.25);
}

TEST(Convergence, UniformGridIsDeterministicAndFittedOnItsMse) {
    const ConvergenceResult r = measure(PatternKind::zoneplate, {SamplerKind::uniform});
    for (const ConvergencePoint& p : r.points) {
        EXPECT_EQ(p.variance, 0.0);
        EXPECT_GT(p.mse, 0.0);
    }
    EXPECT_EQ(fit_of(r, SamplerKind::uniform).quantity, "mse");
    EXPECT_TRUE(std::isfinite(fit_of(r, SamplerKind::uniform).slope));
}

TEST(Convergence, RegionAndDistinctCounts) {
    const Pattern p(PatternKind::edge, 16, 16);
    ConvergenceOptions o;
    o.samplers = {SamplerKind::stratified, SamplerKind::sobol};
    o.spp = {2, 3, 4, 16};  // stratified: 4, 4, 4, 16; sobol: 2, 4, 4, 16
    o.trials = 4;
    o.keep_images = true;
    o.region = {0, 0, 3, 16};  // left of the edge: constant 0, no variance at all
    const ConvergenceResult r = run_convergence(pattern_trials(p), p.reference(), 16, 16, o);
    ASSERT_EQ(r.points.size(), 5u);
    EXPECT_EQ(r.points[0].spp, 4);
    EXPECT_EQ(r.points[1].spp, 16);
    EXPECT_EQ(r.points[2].spp, 2);
    for (const ConvergencePoint& pt : r.points) {
        EXPECT_EQ(pt.variance, 0.0);
        EXPECT_EQ(pt.mse, 0.0);
        ASSERT_EQ(pt.variance_image.size(), 256u);
        double total = 0;
        for (float v : pt.variance_image) total += v;
        EXPECT_GT(total, 0.0);  // the edge pixels outside the region do vary
    }
}

TEST(Convergence, BadOptionsAreRejected) {
    const Pattern p(PatternKind::gradient, 8, 8);
    const auto ref = p.reference();
    const auto run = [&](ConvergenceOptions o) { return run_convergence(pattern_trials(p), ref, 8, 8, o); };
    ConvergenceOptions good;
    good.samplers = {SamplerKind::random};
    good.spp = {1, 4};
    good.trials = 2;
    good.region = {0, 0, 8, 8};
    EXPECT_NO_THROW(run(good));
    auto o = good;
    o.trials = 1;
    EXPECT_THROW(run(o), InvalidArgument);
    o = good;
    o.spp = {4, 0};
    EXPECT_THROW(run(o), InvalidArgument);
    o = good;
    o.samplers.clear();
    EXPECT_THROW(run(o), InvalidArgument);
    o = good;
    o.region = {2, 2, 2, 5};
    EXPECT_THROW(run(o), InvalidArgument);
    o = good;
    o.region = {0, 0, 9, 8};
    EXPECT_THROW(run(o), InvalidArgument);
    EXPECT_THROW(parse_pattern_kind("checkerboard"), InvalidArgument);
    EXPECT_THROW(Pattern(PatternKind::edge, 0, 4), InvalidArgument);
}

}  // namespace
}  // namespace boxwood::render::analysis
