// The sampling lab (see convergence.h): test patterns with exact pixel integrals, the trial
// loop, per-pixel variance and MSE, and the log-log fit.
#include "boxwood/render/analysis/convergence.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "boxwood/core/error.h"
#include "boxwood/core/strings.h"

namespace boxwood::render::analysis {

namespace {

constexpr double pi = std::numbers::pi;
constexpr int burst_count = 6;
constexpr double burst_cycles_per_pixel[burst_count] = {1.0 / 16, 1.0 / 8, 1.0 / 4, 1.0 / 2, 1.0, 2.0};
constexpr double edge_angle = 0.3;  // radians from the vertical

// 8-point Gauss-Legendre on [-1, 1] (exact for polynomials of degree 15).
constexpr double gl_nodes[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
constexpr double gl_weights[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

/// Area of { p in [x0, x0+1] x [y0, y0+1] : nx*px + ny*py > c } (Sutherland-Hodgman clip of
/// the square by the half-plane, then the shoelace formula).
double half_plane_area(double x0, double y0, double nx, double ny, double c) {
    const double sx[4] = {x0, x0 + 1, x0 + 1, x0}, sy[4] = {y0, y0, y0 + 1, y0 + 1};
    double px[8], py[8];
    int n = 0;
    for (int i = 0; i < 4; ++i) {
        const int j = (i + 1) % 4;
        const double di = nx * sx[i] + ny * sy[i] - c, dj = nx * sx[j] + ny * sy[j] - c;
        if (di > 0) px[n] = sx[i], py[n++] = sy[i];
        if ((di > 0) != (dj > 0)) {
            const double t = di / (di - dj);
            px[n] = sx[i] + t * (sx[j] - sx[i]);
            py[n++] = sy[i] + t * (sy[j] - sy[i]);
        }
    }
    double area = 0;
    for (int i = 0; i < n; ++i) {
        const int j = (i + 1) % n;
        area += px[i] * py[j] - px[j] * py[i];
    }
    return std::abs(0.5 * area);
}

}  // namespace

std::vector<std::string> pattern_names() { return {"multiburst", "zoneplate", "csf", "gradient", "edge"}; }

PatternKind parse_pattern_kind(const std::string& name) {
    const auto names = pattern_names();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return PatternKind(i);
    throw InvalidArgument("unknown pattern '" + name + "' (expected " + join_names(names) + ")");
}

std::string to_string(PatternKind kind) { return pattern_names()[std::size_t(kind)]; }

Pattern::Pattern(PatternKind kind, int width, int height) : kind_(kind), width_(width), height_(height) {
    if (width < 1 || height < 1)
        throw InvalidArgument("pattern size " + std::to_string(width) + "x" + std::to_string(height) + ": must be >= 1x1");
    // multiburst: six slots across the image; each burst fills the middle 80% of its slot and
    // holds a whole number of half cycles, so it starts and ends at the grey level 0.5.
    const double slot = double(width) / burst_count;
    for (int k = 0; k < burst_count; ++k) {
        burst_x0_[k] = slot * (k + 0.1);
        burst_x1_[k] = slot * (k + 0.9);
        const double w = burst_x1_[k] - burst_x0_[k];
        const double half_cycles = std::max(1.0, std::round(2.0 * w * burst_cycles_per_pixel[k]));
        burst_omega_[k] = pi * half_cycles / w;
    }
    zone_k_ = 1.0 / (0.5 * std::min(width, height));
    // csf: f(x) = f0 (f1/f0)^(x/W) cycles per pixel; phi(x) = a (exp(b x) - 1).
    const double f0 = 0.02, f1 = 1.0;
    csf_b_ = std::log(f1 / f0) / width;
    csf_a_ = f0 / csf_b_;
    edge_nx_ = std::cos(edge_angle);
    edge_ny_ = -std::sin(edge_angle);
    edge_c_ = edge_nx_ * (0.5 * width + 0.123) + edge_ny_ * (0.5 * height);
}

double Pattern::value(double x, double y) const {
    switch (kind_) {
    case PatternKind::multiburst:
        for (int k = 0; k < burst_count; ++k)
            if (x >= burst_x0_[k] && x < burst_x1_[k]) return 0.5 + 0.5 * std::sin(burst_omega_[k] * (x - burst_x0_[k]));
        return 0.5;
    case PatternKind::zoneplate: {
        const double dx = x - 0.5 * width_, dy = y - 0.5 * height_;
        return 0.5 + 0.5 * std::cos(pi * zone_k_ * (dx * dx + dy * dy));
    }
    case PatternKind::csf: {
        const double contrast = std::pow(10.0, -2.0 * y / height_);
        return 0.5 + 0.5 * contrast * std::sin(2.0 * pi * csf_a_ * std::expm1(csf_b_ * x));
    }
    case PatternKind::gradient: {
        const double u = x / width_ - 0.35, v = y / height_ - 0.4;
        return std::exp(-(u * u + v * v) / (2.0 * 0.3 * 0.3));
    }
    case PatternKind::edge: return edge_nx_ * x + edge_ny_ * y > edge_c_ ? 1.0 : 0.0;
    }
    return 0.0;
}

double Pattern::pixel_integral(int px, int py) const {
    if (kind_ == PatternKind::edge) return half_plane_area(px, py, edge_nx_, edge_ny_, edge_c_);
    if (kind_ == PatternKind::multiburst) {
        // f depends on x only: integrate 0.5 + 0.5 sin(w (x - x0)) in closed form piece by piece.
        const double a = px, b = px + 1.0;
        double sum = 0.5;  // the constant 0.5 over the whole pixel
        for (int k = 0; k < burst_count; ++k) {
            const double lo = std::max(a, burst_x0_[k]), hi = std::min(b, burst_x1_[k]);
            if (hi <= lo) continue;
            const double w = burst_omega_[k];
            sum += 0.5 / w * (std::cos(w * (lo - burst_x0_[k])) - std::cos(w * (hi - burst_x0_[k])));
        }
        return sum;
    }
    // Smooth patterns: composite Gauss-Legendre, 4x4 sub-cells of 8x8 points.
    constexpr int cells = 4;
    const double h = 1.0 / cells;
    double sum = 0.0;
    for (int cy = 0; cy < cells; ++cy)
        for (int cx = 0; cx < cells; ++cx) {
            const double mx = px + (cx + 0.5) * h, my = py + (cy + 0.5) * h;
            for (int j = 0; j < 8; ++j) {
                const double ty = (j < 4 ? -gl_nodes[j] : gl_nodes[j - 4]), wy = gl_weights[j % 4];
                for (int i = 0; i < 8; ++i) {
                    const double tx = (i < 4 ? -gl_nodes[i] : gl_nodes[i - 4]), wx = gl_weights[i % 4];
                    sum += wx * wy * value(mx + 0.5 * h * tx, my + 0.5 * h * ty);
                }
            }
        }
    return sum * 0.25 * h * h;  // each sub-cell: (h/2)^2 times the weights on [-1,1]^2
}

std::vector<double> Pattern::reference() const {
    std::vector<double> out(std::size_t(width_) * std::size_t(height_));
    tbb::parallel_for(0, height_, [&](int y) {
        for (int x = 0; x < width_; ++x) out[std::size_t(y) * std::size_t(width_) + std::size_t(x)] = pixel_integral(x, y);
    });
    return out;
}

TrialRenderer pattern_trials(const Pattern& pattern, int threads) {
    return [pattern, threads](SamplerKind kind, int spp, std::uint64_t seed, std::span<float> out) {
        const std::unique_ptr<Sampler> prototype = make_sampler(kind, spp, seed);
        const int n = prototype->samples_per_pixel();
        const int w = pattern.width(), h = pattern.height();
        tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, h, 1), [&](const tbb::blocked_range<int>& rows) {
                const std::unique_ptr<Sampler> sampler = prototype->clone();
                for (int y = rows.begin(); y != rows.end(); ++y)
                    for (int x = 0; x < w; ++x) {
                        // The camera's film position of sample i (renderer.cpp: x + film_sample.x).
                        double sum = 0.0;
                        for (int i = 0; i < n; ++i) {
                            sampler->start(std::uint32_t(x), std::uint32_t(y), std::uint32_t(i));
                            const Vec2f f = sampler->next_2d();
                            sum += pattern.value(double(float(x) + f.x), double(float(y) + f.y));
                        }
                        out[std::size_t(y) * std::size_t(w) + std::size_t(x)] = float(sum / n);
                    }
            });
        });
    };
}

void ConvergenceOptions::validate(int width, int height) const {
    if (samplers.empty()) throw InvalidArgument("--samplers: no sampler given");
    if (spp.empty()) throw InvalidArgument("--spp: no sample count given");
    for (int s : spp)
        if (s < 1) throw InvalidArgument("--spp " + std::to_string(s) + ": every count must be >= 1");
    if (trials < 2) throw InvalidArgument("--trials " + std::to_string(trials) + ": need at least 2 trials for a variance");
    if (fit_min_spp < 1) throw InvalidArgument("--fit-min-spp " + std::to_string(fit_min_spp) + ": must be >= 1");
    {
        // A slope needs two sample counts: with fewer the fit (and `slopes` in the JSON) is empty.
        std::vector<int> fitted;
        for (int s : spp)
            if (s >= fit_min_spp && std::find(fitted.begin(), fitted.end(), s) == fitted.end()) fitted.push_back(s);
        if (fitted.size() < 2)
            throw InvalidArgument("--spp: need at least two different counts >= --fit-min-spp " +
                                  std::to_string(fit_min_spp) + " to fit a slope");
    }
    if (region.x0 < 0 || region.y0 < 0 || region.x1 > width || region.y1 > height || region.x1 <= region.x0 ||
        region.y1 <= region.y0)
        throw InvalidArgument("--region " + std::to_string(region.x0) + "," + std::to_string(region.y0) + "," +
                              std::to_string(region.x1) + "," + std::to_string(region.y1) +
                              ": must be a non-empty rectangle x0,y0,x1,y1 inside the " + std::to_string(width) + "x" +
                              std::to_string(height) + " image");
}

ConvergenceResult run_convergence(const TrialRenderer& render_trial, std::span<const double> reference, int width,
                                  int height, const ConvergenceOptions& options, const ConvergenceProgress& progress) {
    options.validate(width, height);
    const std::size_t pixels = std::size_t(width) * std::size_t(height);
    if (reference.size() != pixels) throw InvalidArgument("reference image size does not match the image");

    // The distinct effective counts of each sampler, ascending.
    std::vector<std::vector<int>> counts;
    int total = 0;
    for (SamplerKind kind : options.samplers) {
        std::vector<int> c;
        for (int s : options.spp) c.push_back(effective_spp(kind, s));
        std::sort(c.begin(), c.end());
        c.erase(std::unique(c.begin(), c.end()), c.end());
        total += int(c.size());
        counts.push_back(std::move(c));
    }

    ConvergenceResult result;
    result.width = width;
    result.height = height;
    std::vector<float> estimate(pixels);
    std::vector<double> mean(pixels), m2(pixels), sq_error(pixels);
    int done = 0;
    for (std::size_t s = 0; s < options.samplers.size(); ++s) {
        const SamplerKind kind = options.samplers[s];
        std::vector<double> xs, variances, mses;
        for (int spp : counts[s]) {
            if (progress) progress(done, total, kind, spp);
            const auto start = std::chrono::steady_clock::now();
            std::fill(mean.begin(), mean.end(), 0.0);
            std::fill(m2.begin(), m2.end(), 0.0);
            std::fill(sq_error.begin(), sq_error.end(), 0.0);
            for (int t = 1; t <= options.trials; ++t) {
                render_trial(kind, spp, options.seed + std::uint64_t(t), estimate);
                // Welford's update per pixel: the variance across trials without cancellation.
                for (std::size_t p = 0; p < pixels; ++p) {
                    const double v = estimate[p], d = v - mean[p];
                    mean[p] += d / t;
                    m2[p] += d * (v - mean[p]);
                    sq_error[p] += (v - reference[p]) * (v - reference[p]);
                }
            }
            ConvergencePoint point;
            point.sampler = kind;
            point.spp = spp;
            double var_sum = 0.0, mse_sum = 0.0;
            if (options.keep_images) point.variance_image.assign(pixels, 0.0f);
            for (std::size_t p = 0; p < pixels; ++p) {
                const double var = m2[p] / (options.trials - 1);
                if (options.keep_images) point.variance_image[p] = float(var);
                const int x = int(p % std::size_t(width)), y = int(p / std::size_t(width));
                if (x < options.region.x0 || x >= options.region.x1 || y < options.region.y0 || y >= options.region.y1)
                    continue;
                var_sum += var;
                mse_sum += sq_error[p] / options.trials;
            }
            point.variance = var_sum / options.region.pixels();
            point.mse = mse_sum / options.region.pixels();
            point.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            xs.push_back(spp);
            variances.push_back(point.variance);
            mses.push_back(point.mse);
            result.points.push_back(std::move(point));
            ++done;
        }
        const bool deterministic = std::all_of(variances.begin(), variances.end(), [](double v) { return v <= 0.0; });
        SlopeFit fit = fit_log_log(xs, deterministic ? mses : variances, options.fit_min_spp);
        if (deterministic) fit.quantity = "mse";
        result.fits.emplace_back(kind, fit);
    }
    if (progress) progress(done, total, options.samplers.back(), 0);
    return result;
}

SlopeFit fit_log_log(std::span<const double> x, std::span<const double> y, double min_x) {
    std::vector<double> lx, ly;
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
        if (x[i] >= min_x && x[i] > 0 && y[i] > 0 && std::isfinite(y[i])) {
            lx.push_back(std::log(x[i]));
            ly.push_back(std::log(y[i]));
        }
    SlopeFit fit;
    fit.points = int(lx.size());
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    if (fit.points < 2) {
        fit.slope = fit.intercept = fit.ci_low = fit.ci_high = nan;
        fit.stderr_slope = inf;
        return fit;
    }
    const double n = fit.points;
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) mx += lx[i], my += ly[i];
    mx /= n;
    my /= n;
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) {
        sxx += (lx[i] - mx) * (lx[i] - mx);
        sxy += (lx[i] - mx) * (ly[i] - my);
    }
    if (sxx <= 0) {  // all at one spp
        fit.slope = fit.intercept = fit.ci_low = fit.ci_high = nan;
        fit.stderr_slope = inf;
        return fit;
    }
    fit.slope = sxy / sxx;
    fit.intercept = my - fit.slope * mx;
    if (fit.points <= 2) {
        fit.stderr_slope = inf;
        fit.ci_low = -inf;
        fit.ci_high = inf;
        return fit;
    }
    double ssr = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) {
        const double r = ly[i] - (fit.intercept + fit.slope * lx[i]);
        ssr += r * r;
    }
    fit.stderr_slope = std::sqrt(ssr / (n - 2) / sxx);
    const double t = student_t_975(fit.points - 2);
    fit.ci_low = fit.slope - t * fit.stderr_slope;
    fit.ci_high = fit.slope + t * fit.stderr_slope;
    return fit;
}

double student_t_975(int dof) {
    static constexpr double table[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                         2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                         2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
    if (dof < 1) return std::numeric_limits<double>::infinity();
    if (dof <= 30) return table[dof - 1];
    // Cornish-Fisher expansion around the normal quantile.
    const double z = 1.959963984540054, d = dof;
    return z + (z * z * z + z) / (4 * d) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * d * d);
}

}  // namespace boxwood::render::analysis
