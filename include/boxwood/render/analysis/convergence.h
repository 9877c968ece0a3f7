#pragma once
/// \file convergence.h
/// The sampling lab behind `boxwood convergence`: procedural test patterns on the image plane
/// with exact (or high-order quadrature) pixel integrals, the trial loop that renders M
/// independent estimates (one seed each) of every pixel per (sampler, spp), the per-pixel
/// variance across trials and the MSE against a reference, and the least-squares log-log fit
/// of variance against spp with a confidence interval from the residuals.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "boxwood/render/sampler/sampler.h"

namespace boxwood::render::analysis {

/// The procedural targets (see Pattern for their definitions).
enum class PatternKind : std::uint8_t { multiburst, zoneplate, csf, gradient, edge };
std::vector<std::string> pattern_names();                    ///< in the order of PatternKind
PatternKind parse_pattern_kind(const std::string& name);      ///< InvalidArgument if unknown
std::string to_string(PatternKind kind);

/// A grey-level test image f(x, y) in [0, 1] on the film of a width x height image, (x, y) in
/// pixel units as the camera uses them (pixel (i, j) covers [i, i+1) x [j, j+1), row 0 at the
/// top). A pixel's value is the box-filtered integral of f over the pixel, which is what the
/// renderer estimates with its camera samples (dimension 0 of the sampler).
///  - multiburst: six vertical bursts of sine bars, 0.5 + 0.5 sin, of rising frequency along x
///    (about 0.06, 0.125, 0.25, 0.5, 1 and 2 cycles per pixel; each burst holds a whole number
///    of half cycles so f is continuous), separated by flat grey gaps.
///  - zoneplate: 0.5 + 0.5 cos(pi k r^2), r from the image centre in pixels; the local
///    frequency k r reaches 1 cycle per pixel at r = min(width, height) / 2.
///  - csf: contrast-sensitivity chart: 0.5 + 0.5 c(y) sin(2 pi phi(x)), frequency rising
///    geometrically from 0.02 to 1 cycle per pixel along x, contrast c falling from 1 at the top
///    to 0.01 at the bottom (logarithmically).
///  - gradient: a smooth Gaussian ramp exp(-|p - c|^2 / (2 s^2)) in normalised coordinates,
///    c = (0.35, 0.4), s = 0.3 (smooth everywhere: no edges, no high frequencies).
///  - edge: one sharp straight edge through the image centre, tilted 0.3 rad from the vertical;
///    1 on its right, 0 on its left.
class Pattern {
public:
    Pattern(PatternKind kind, int width, int height);

    PatternKind kind() const { return kind_; }
    int width() const { return width_; }
    int height() const { return height_; }
    /// f at film position (x, y) in pixels.
    double value(double x, double y) const;
    /// The exact integral of f over pixel (px, py) for multiburst (closed form) and edge (the
    /// area of the half-plane inside the pixel); composite 8x8-point Gauss-Legendre on 4x4
    /// sub-cells for the smooth ones (error far below any estimator's at 1024 spp).
    double pixel_integral(int px, int py) const;
    /// pixel_integral for every pixel, row by row.
    std::vector<double> reference() const;

private:
    PatternKind kind_;
    int width_, height_;
    double burst_x0_[6] = {}, burst_x1_[6] = {}, burst_omega_[6] = {};
    double zone_k_ = 0.0, csf_a_ = 0.0, csf_b_ = 0.0;
    double edge_nx_ = 0.0, edge_ny_ = 0.0, edge_c_ = 0.0;
};

/// A half-open pixel rectangle [x0, x1) x [y0, y1) over which statistics are averaged.
struct Region {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int pixels() const { return (x1 - x0) * (y1 - y0); }
};

/// Renders one trial: for sampler `kind` at `spp` (already effective_spp) and `seed`, fills
/// `out` (width x height values, row by row) with each pixel's estimate. Must be
/// deterministic in its arguments and may use several threads.
using TrialRenderer = std::function<void(SamplerKind kind, int spp, std::uint64_t seed, std::span<float> out)>;

/// A TrialRenderer that estimates `pattern` through the samplers' pixel dimension (the mean
/// of f at the pixel's camera sample positions), rows in parallel on `threads` (0 = all).
TrialRenderer pattern_trials(const Pattern& pattern, int threads = 0);

struct ConvergenceOptions {
    std::vector<SamplerKind> samplers;  ///< non-empty
    std::vector<int> spp;               ///< requested counts, each >= 1 (rounded per sampler)
    int trials = 16;                    ///< M >= 2 independent trials (seeds seed+1 .. seed+M)
    std::uint64_t seed = 0;
    Region region;                      ///< statistics averaged over this region (non-empty)
    bool keep_images = false;           ///< keep each point's per-pixel variance image
    int fit_min_spp = 1;                ///< fit only points with spp >= this
    /// Throws InvalidArgument naming the option: no samplers, spp < 1, trials < 2, an empty
    /// region or one outside width x height, fit_min_spp < 1.
    void validate(int width, int height) const;
};

/// One measured (sampler, spp).
struct ConvergencePoint {
    SamplerKind sampler{};
    int spp = 0;             ///< samples per pixel used (effective_spp of the request)
    double variance = 0.0;   ///< per-pixel variance of the estimate across trials, region mean
    double mse = 0.0;        ///< per-pixel mean squared error against the reference, region mean
    double seconds = 0.0;    ///< time of the M trials
    std::vector<float> variance_image;  ///< per-pixel variance (width x height) if kept
};

/// A least-squares line through (log spp, log y).
struct SlopeFit {
    double slope = 0.0, intercept = 0.0;
    double stderr_slope = 0.0;   ///< standard error of the slope from the residuals (inf if n <= 2)
    double ci_low = 0.0, ci_high = 0.0;  ///< 95% interval: slope -/+ t(0.975, n-2) * stderr
    int points = 0;              ///< points used (y > 0 and spp >= fit_min_spp)
    std::string quantity = "variance";  ///< "variance", or "mse" when the variance is 0 throughout
};

struct ConvergenceResult {
    int width = 0, height = 0;
    std::vector<ConvergencePoint> points;           ///< by sampler (in options order), then spp
    std::vector<std::pair<SamplerKind, SlopeFit>> fits;  ///< one per sampler
};

/// Progress: (points done, points total, sampler, spp).
using ConvergenceProgress = std::function<void(int done, int total, SamplerKind kind, int spp)>;

/// Runs the lab: for each sampler and each distinct effective spp, M trials of `render_trial`,
/// then per pixel the unbiased variance across trials and the mean squared error against
/// `reference` (width x height values), averaged over the region; then one fit per sampler.
/// A sampler whose variance is 0 at every spp (a deterministic pattern: uniform's pixel-centre
/// grid) is fitted on its MSE instead, and the fit says so in `quantity`.
ConvergenceResult run_convergence(const TrialRenderer& render_trial, std::span<const double> reference, int width,
                                  int height, const ConvergenceOptions& options,
                                  const ConvergenceProgress& progress = {});

/// Least-squares fit of log(y) against log(x) over the points with x >= min_x and y > 0.
SlopeFit fit_log_log(std::span<const double> x, std::span<const double> y, double min_x = 0.0);

/// The 0.975 quantile of Student's t with `dof` >= 1 degrees of freedom (table to 30, then an
/// asymptotic series; inf for dof < 1).
double student_t_975(int dof);

}  // namespace boxwood::render::analysis
