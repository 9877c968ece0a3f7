#include "boxwood/render/renderer.h"

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <unistd.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "boxwood/core/byte_size.h"
#include "boxwood/core/error.h"

namespace boxwood::render {

namespace {
constexpr double bytes_per_pixel = 3 * 4 + 4 + 1 + 3 + 3 * 4;  // film, variance, done flag, PNG, EXR planes
}  // namespace

void RenderOptions::validate() const {
    if (width < 1) throw InvalidArgument("--width " + std::to_string(width) + ": must be >= 1");
    if (height < 1) throw InvalidArgument("--height " + std::to_string(height) + ": must be >= 1");
    if (spp < 1) throw InvalidArgument("--spp " + std::to_string(spp) + ": must be >= 1");
    // Samplers round up to powers of two or squares: beyond 2^24 their int counts overflow.
    if (spp > (1 << 24)) throw InvalidArgument("--spp " + std::to_string(spp) + ": at most 16777216");
    if (threads < 0) throw InvalidArgument("--threads " + std::to_string(threads) + ": must be >= 0");
    if (!(target_error >= 0.0) || !std::isfinite(target_error))
        throw InvalidArgument("--target-error " + std::to_string(target_error) + ": must be finite and >= 0");
    if (target_error > 0.0) {
        if (max_spp < spp)
            throw InvalidArgument("--max-spp " + std::to_string(max_spp) + ": must be >= --spp " + std::to_string(spp));
        if (max_spp > (1 << 24)) throw InvalidArgument("--max-spp " + std::to_string(max_spp) + ": at most 16777216");
        if (sampler == SamplerKind::uniform || sampler == SamplerKind::stratified || sampler == SamplerKind::hammersley)
            throw InvalidArgument("--target-error: sampler '" + to_string(sampler) +
                                  "' is a fixed-size pattern whose prefixes are not spread over the pixel; use a "
                                  "progressive one (random, halton, sobol, r2)");
    }
    const double need = double(width) * double(height) * bytes_per_pixel;
    const double have = max_memory > 0 ? double(max_memory) : double(physical_memory_bytes());
    if (width > (1 << 20) || height > (1 << 20))
        throw InvalidArgument("--width " + std::to_string(width) + " --height " + std::to_string(height) +
                              ": at most 1048576 pixels a side");
    if (need > 0.5 * have)
        throw InvalidArgument("--width " + std::to_string(width) + " --height " + std::to_string(height) +
                              ": the image needs " + format_bytes(need) + ", more than half of the memory limit of " +
                              format_bytes(have) + " (--max-memory; the default is this machine's memory)");
}

int tile_count(const RenderOptions& o) {
    const int tx = (o.width + o.tile_size - 1) / o.tile_size, ty = (o.height + o.tile_size - 1) / o.tile_size;
    return tx * ty;
}

namespace {

/// Running sums of one pixel during adaptive sampling.
struct PixelSums {
    double rgb[3] = {0, 0, 0}, lum = 0, lum_sq = 0;
    int n = 0;          ///< samples taken
    int target = 0;     ///< samples to have after this pass
    bool active = true;
    double sample_variance() const {
        if (n < 2) return 0.0;
        const double mean = lum / n;
        return std::max(0.0, (lum_sq - n * mean * mean) / (n - 1));
    }
};

/// Adaptive sampling in passes. Pass 0 gives every pixel the first batch; after each pass, a
/// pixel stops when sqrt(v / n) <= target_error, v the largest sample variance in its 3x3
/// neighbourhood (its own included), else it doubles its count (up to max_spp) in the next pass.
/// Taking the neighbourhood's variance is what keeps a pixel whose first few samples happen to
/// agree (a binary ao or visibility integrand: with 4 samples and p = 0.8, 41% of the time)
/// from stopping on a variance of 0 while its neighbours are clearly noisy. Decisions depend
/// only on the sums after each pass, and the sums only on (seed, pixel, sample index), so the
/// result is the same at any thread count.
Film render_adaptive(const RenderScene& scene, const ThinLensCamera& camera, const Integrator& integrator,
                     const RenderOptions& options, RenderStats* stats, const RenderControl& control) {
    const auto start = std::chrono::steady_clock::now();
    const std::unique_ptr<Sampler> prototype = make_sampler(options.sampler, options.max_spp, options.seed, options.rng);
    const int max_spp = prototype->samples_per_pixel();
    const int first_batch = std::min(max_spp, std::max(2, effective_spp(options.sampler, options.spp)));
    const int w = options.width, h = options.height;
    const std::size_t pixels = std::size_t(w) * std::size_t(h);
    std::vector<PixelSums> sums(pixels);
    for (PixelSums& s : sums) s.target = first_batch;
    const int ts = options.tile_size;
    const int tiles_x = (w + ts - 1) / ts;
    const int tiles = tile_count(options);
    std::atomic<bool> cancelled{false};
    std::atomic<int> first_pass_tiles{0};
    tbb::enumerable_thread_specific<std::uint64_t> ray_counts(0);
    const bool thin_lens = camera.params().aperture > 0.0f;
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);

    for (int pass = 0;; ++pass) {
        // 1. Take each active pixel from n to its target, tiles in parallel.
        const auto render_tile = [&](int tile) {
            if (cancelled.load(std::memory_order_relaxed)) return;
            const std::unique_ptr<Sampler> sampler = prototype->clone();
            std::uint64_t& rays = ray_counts.local();
            const int x0 = (tile % tiles_x) * ts, y0 = (tile / tiles_x) * ts;
            const int x1 = std::min(x0 + ts, w), y1 = std::min(y0 + ts, h);
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    if (control.cancel && control.cancel->load(std::memory_order_relaxed)) {
                        cancelled = true;
                        return;
                    }
                    PixelSums& s = sums[std::size_t(y) * std::size_t(w) + std::size_t(x)];
                    if (!s.active) continue;
                    for (int i = s.n; i < s.target; ++i) {
                        sampler->start(std::uint32_t(x), std::uint32_t(y), std::uint32_t(i));
                        const Vec2f film_sample = sampler->next_2d();
                        Vec2f lens_sample;
                        if (thin_lens) lens_sample = sampler->next_2d();
                        else sampler->skip_2d();
                        const Ray ray = camera.generate_ray(float(x) + film_sample.x, float(y) + film_sample.y, lens_sample);
                        Vec3 value = integrator.li(ray, *sampler, rays);
                        if (!is_finite(value)) value = {};
                        s.rgb[0] += value.x;
                        s.rgb[1] += value.y;
                        s.rgb[2] += value.z;
                        const double lum = 0.2126 * value.x + 0.7152 * value.y + 0.0722 * value.z;
                        s.lum += lum;
                        s.lum_sq += lum * lum;
                    }
                    s.n = s.target;
                }
            if (pass == 0) {
                first_pass_tiles.fetch_add(1, std::memory_order_relaxed);
                if (control.tiles_done) control.tiles_done->fetch_add(1, std::memory_order_relaxed);
            }
        };
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1),
                              [&](const tbb::blocked_range<int>& r) {
                                  for (int t = r.begin(); t != r.end(); ++t) render_tile(t);
                              },
                              tbb::simple_partitioner());
        });
        if (cancelled.load()) break;

        // 2. Decide, from the sums only: stop, or double.
        std::vector<double> variance(pixels);
        for (std::size_t p = 0; p < pixels; ++p) variance[p] = sums[p].sample_variance();
        bool any = false;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                PixelSums& s = sums[std::size_t(y) * std::size_t(w) + std::size_t(x)];
                if (!s.active) continue;
                double v = 0.0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int nx = x + dx, ny = y + dy;
                        if (nx >= 0 && ny >= 0 && nx < w && ny < h)
                            v = std::max(v, variance[std::size_t(ny) * std::size_t(w) + std::size_t(nx)]);
                    }
                if (s.n >= max_spp || std::sqrt(v / s.n) <= options.target_error) {
                    s.active = false;
                } else {
                    s.target = std::min(2 * s.n, max_spp);
                    any = true;
                }
            }
        if (!any) break;
    }

    // 3. The film: means, the variance of each mean, the counts.
    Film film(w, h, options.variance);
    film.spp_map.assign(pixels, 0.0f);
    double total = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
        const PixelSums& s = sums[p];
        if (s.n == 0) continue;  // cancelled before this pixel
        for (int c = 0; c < 3; ++c) film.rgb[3 * p + std::size_t(c)] = float(s.rgb[c] / s.n);
        if (!film.variance.empty()) film.variance[p] = float(s.sample_variance() / s.n);
        film.spp_map[p] = float(s.n);
        film.done[p] = 1;
        total += s.n;
    }
    if (stats) {
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        stats->rays = 0;
        for (std::uint64_t c : ray_counts) stats->rays += c;
        stats->tiles_done = first_pass_tiles.load();
        stats->tiles_total = tiles;
        stats->complete = !cancelled.load();
        stats->spp = max_spp;
        stats->mean_spp = total / double(pixels);
    }
    return film;
}

}  // namespace

Film render(const RenderScene& scene, const ThinLensCamera& camera, const Integrator& integrator,
            const RenderOptions& options, RenderStats* stats, const RenderControl& control) {
    options.validate();
    if (options.target_error > 0.0) return render_adaptive(scene, camera, integrator, options, stats, control);
    const auto start = std::chrono::steady_clock::now();
    const std::unique_ptr<Sampler> prototype = make_sampler(options.sampler, options.spp, options.seed, options.rng);
    const int spp = prototype->samples_per_pixel();
    Film film(options.width, options.height, options.variance);
    const int ts = options.tile_size;
    const int tiles_x = (options.width + ts - 1) / ts;
    const int tiles = tile_count(options);
    std::atomic<int> tiles_done{0};
    std::atomic<bool> cancelled{false};
    tbb::enumerable_thread_specific<std::uint64_t> ray_counts(0);
    const bool thin_lens = camera.params().aperture > 0.0f;  // generate_ray reads the lens sample
    const bool keep_variance = !film.variance.empty() && spp > 1;
    const bool lookahead = !thin_lens && !prototype->in_order();
    const bool integrator_draws = integrator.draws_samples();
    const bool packets = options.packets && lookahead && integrator.takes_first_hit();

    const auto render_tile = [&](int tile) {
        if (cancelled.load(std::memory_order_relaxed)) return;
        const std::unique_ptr<Sampler> sampler = prototype->clone();
        std::uint64_t& rays = ray_counts.local();
        const int x0 = (tile % tiles_x) * ts, y0 = (tile / tiles_x) * ts;
        const int x1 = std::min(x0 + ts, options.width), y1 = std::min(y0 + ts, options.height);
        // Lookahead: with a pinhole camera and a stateless pattern, the camera ray of the next
        // sample is generated (by a second sampler, same values) before the current one is
        // traced, so the hash -> sample -> direction -> sqrt chain overlaps the traversal
        // instead of preceding it. Images are unchanged: the integrator's sampler is started
        // and skipped past the camera dimensions exactly as before.
        const std::unique_ptr<Sampler> camera_sampler = lookahead ? prototype->clone() : nullptr;
        const auto camera_ray = [&](int x, int y, int i) {
            camera_sampler->start(std::uint32_t(x), std::uint32_t(y), std::uint32_t(i));
            const Vec2f f = camera_sampler->next_2d();
            return camera.generate_ray(float(x) + f.x, float(y) + f.y, Vec2f{});
        };
        // Per pixel: box filter sums in sample order, then the film (the same code for both paths).
        const auto finish_pixel = [&](int x, int y, const double sum[3], double lum_sum, double lum_sq) {
            const std::size_t p = std::size_t(y) * std::size_t(options.width) + std::size_t(x);
            for (int c = 0; c < 3; ++c) film.rgb[3 * p + std::size_t(c)] = float(spp == 1 ? sum[c] : sum[c] / spp);
            if (keep_variance) {
                const double mean = lum_sum / spp;
                const double sample_var = std::max(0.0, (lum_sq - spp * mean * mean) / (spp - 1));
                film.variance[p] = float(sample_var / spp);
            }
            film.done[p] = 1;
        };
        if (packets) {
            // 4x4 pixel blocks; per sample index, the block's camera rays go down together as one
            // packet, then each pixel's sample is finished by the integrator from its first hit,
            // in the pixel's sample order: the same values and sums as one ray at a time.
            for (int by = y0; by < y1; by += 4)
                for (int bx = x0; bx < x1; bx += 4) {
                    if (control.cancel && control.cancel->load(std::memory_order_relaxed)) {
                        cancelled = true;
                        return;
                    }
                    const int bw = std::min(4, x1 - bx), bh = std::min(4, y1 - by), n = bw * bh;
                    double sum[16][3] = {}, lum_sum[16] = {}, lum_sq[16] = {};
                    Ray rays_in[16];
                    Hit hits[16];
                    for (int i = 0; i < spp; ++i) {
                        for (int k = 0; k < n; ++k) rays_in[k] = camera_ray(bx + k % bw, by + k / bw, i);
                        scene.accel->intersect_packet({rays_in, std::size_t(n)}, (1u << n) - 1u,
                                                      {hits, std::size_t(n)});
                        for (int k = 0; k < n; ++k) {
                            const int x = bx + k % bw, y = by + k / bw;
                            if (integrator_draws) {
                                sampler->start(std::uint32_t(x), std::uint32_t(y), std::uint32_t(i));
                                sampler->skip_2d();  // the film position, drawn by camera_sampler
                                sampler->skip_2d();  // the lens, unused by a pinhole
                            }
                            Vec3 value = integrator.li_first(rays_in[k], hits[k], *sampler, rays);
                            if (!is_finite(value)) value = {};  // a NaN/inf sample is dropped (counted as 0)
                            sum[k][0] += value.x;
                            sum[k][1] += value.y;
                            sum[k][2] += value.z;
                            if (keep_variance) {
                                const double lum = 0.2126 * value.x + 0.7152 * value.y + 0.0722 * value.z;
                                lum_sum[k] += lum;
                                lum_sq[k] += lum * lum;
                            }
                        }
                    }
                    for (int k = 0; k < n; ++k) finish_pixel(bx + k % bw, by + k / bw, sum[k], lum_sum[k], lum_sq[k]);
                }
            tiles_done.fetch_add(1, std::memory_order_relaxed);
            if (control.tiles_done) control.tiles_done->fetch_add(1, std::memory_order_relaxed);
            return;
        }
        Ray pending;
        if (lookahead) pending = camera_ray(x0, y0, 0);
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                if (control.cancel && control.cancel->load(std::memory_order_relaxed)) {
                    cancelled = true;
                    return;
                }
                // Box filter: the pixel value is the plain mean of its samples, summed in
                // sample order so the result does not depend on scheduling.
                double sum[3] = {0, 0, 0}, lum_sum = 0, lum_sq = 0;
                for (int i = 0; i < spp; ++i) {
                    Ray ray;
                    if (lookahead) {
                        ray = pending;
                        if (integrator_draws) {
                            sampler->start(std::uint32_t(x), std::uint32_t(y), std::uint32_t(i));
                            sampler->skip_2d();  // the film position, drawn by camera_sampler
                            sampler->skip_2d();  // the lens, unused by a pinhole
                        }
                        // The next sample in tile order: next index, else next pixel of the row,
                        // else the first pixel of the next row (none after the tile's last).
                        if (i + 1 < spp) pending = camera_ray(x, y, i + 1);
                        else if (x + 1 < x1) pending = camera_ray(x + 1, y, 0);
                        else if (y + 1 < y1) pending = camera_ray(x0, y + 1, 0);
                    } else {
                        sampler->start(std::uint32_t(x), std::uint32_t(y), std::uint32_t(i));
                        const Vec2f film_sample = sampler->next_2d();
                        Vec2f lens_sample;
                        if (thin_lens) lens_sample = sampler->next_2d();
                        else sampler->skip_2d();  // a pinhole ignores it; later dimensions are unchanged
                        ray = camera.generate_ray(float(x) + film_sample.x, float(y) + film_sample.y, lens_sample);
                    }
                    Vec3 value = integrator.li(ray, *sampler, rays);
                    if (!is_finite(value)) value = {};  // a NaN/inf sample is dropped (counted as 0)
                    sum[0] += value.x;
                    sum[1] += value.y;
                    sum[2] += value.z;
                    if (keep_variance) {
                        const double lum = 0.2126 * value.x + 0.7152 * value.y + 0.0722 * value.z;
                        lum_sum += lum;
                        lum_sq += lum * lum;
                    }
                }
                finish_pixel(x, y, sum, lum_sum, lum_sq);
            }
        tiles_done.fetch_add(1, std::memory_order_relaxed);
        if (control.tiles_done) control.tiles_done->fetch_add(1, std::memory_order_relaxed);
    };

    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1),
                          [&](const tbb::blocked_range<int>& r) {
                              for (int t = r.begin(); t != r.end(); ++t) render_tile(t);
                          },
                          tbb::simple_partitioner());
    });

    if (stats) {
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        stats->rays = 0;
        for (std::uint64_t c : ray_counts) stats->rays += c;
        stats->tiles_done = tiles_done.load();
        stats->tiles_total = tiles;
        stats->complete = !cancelled.load() && tiles_done.load() == tiles;
        stats->spp = spp;
        stats->mean_spp = spp;
    }
    return film;
}

}  // namespace boxwood::render
