#pragma once
/// \file renderer.h
/// Renders a RenderScene through a camera, a sampler and an integrator into a Film: square
/// tiles in parallel (oneTBB), each pixel the mean of its samples (box filter). Deterministic:
/// every pixel depends only on (seed, pixel, sample index), so the film is bit-identical at
/// any thread count.
#include <atomic>
#include <cstdint>

#include "boxwood/render/camera/camera.h"
#include "boxwood/render/film/film.h"
#include "boxwood/render/integrator/integrator.h"
#include "boxwood/render/sampler/sampler.h"

namespace boxwood::render {

struct RenderOptions {
    int width = 640;   ///< pixels, >= 1
    int height = 480;  ///< pixels, >= 1
    int spp = 16;      ///< samples per pixel requested (the sampler may round it: effective_spp)
    SamplerKind sampler = SamplerKind::sobol;
    RngKind rng = RngKind::counter;
    std::uint64_t seed = 0;
    int threads = 0;      ///< 0 = all cores
    int tile_size = 16;   ///< tile edge in pixels
    bool variance = false;  ///< keep the per-pixel variance channel
    /// Adaptive sampling when > 0: each pixel takes `spp` samples (at least 2), then doubles its
    /// count until the standard error of its mean luminance, sqrt(sample variance / n), is at
    /// most target_error, or it reaches max_spp. Needs a progressive sampler (random, halton,
    /// sobol, r2: any prefix of their sequence is well spread); the film gets an spp map.
    double target_error = 0.0;
    int max_spp = 1024;  ///< adaptive only: the most samples a pixel takes (sobol: rounded up to 2^k)
    /// Trace camera rays in packets of 16 (4x4 pixels, one sample index at a time) through
    /// Accel::intersect_packet when the camera is a pinhole, the sampler is stateless, the
    /// integrator takes a first hit (all but heatmap) and sampling is not adaptive. The image
    /// is the same bit for bit either way; only the speed differs.
    bool packets = true;
    /// Memory the render may use, in bytes (the CLI's --max-memory); 0 = this machine's
    /// physical memory. An image whose buffers need more than half of it is refused.
    std::uint64_t max_memory = 0;

    /// Throws InvalidArgument naming the option and value: width/height < 1 or an image too
    /// large for max_memory, spp < 1, threads < 0, target_error < 0 or not finite,
    /// and with target_error > 0: max_spp < spp or a sampler that is not progressive.
    void validate() const;
};

/// What a render did.
struct RenderStats {
    double seconds = 0.0;
    std::uint64_t rays = 0;  ///< every ray traced (camera, bounce, shadow, ao)
    int tiles_done = 0, tiles_total = 0;
    bool complete = false;  ///< false when cancelled part-way
    int spp = 0;            ///< samples per pixel actually used (adaptive: the largest count)
    double mean_spp = 0.0;  ///< mean samples per pixel (adaptive sampling varies it)
};

/// Optional hooks: `cancel` is polled per pixel (a cancelled render leaves the remaining pixels
/// black and returns with complete = false); `tiles_done` is incremented as tiles finish.
struct RenderControl {
    const std::atomic<bool>* cancel = nullptr;
    std::atomic<int>* tiles_done = nullptr;
};

/// Number of tiles an image of this size is cut into.
int tile_count(const RenderOptions& options);

Film render(const RenderScene& scene, const ThinLensCamera& camera, const Integrator& integrator,
            const RenderOptions& options, RenderStats* stats = nullptr, const RenderControl& control = {});

}  // namespace boxwood::render
