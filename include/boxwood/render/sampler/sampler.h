#pragma once
/// \file sampler.h
/// The seven sample patterns. Every pattern is a 2-D point set of N = samples_per_pixel()
/// points per pixel. Dimension 0 is the pixel position; every further dimension (lens, light,
/// bounce, ...) is the same kind of 2-D pattern with its own scramble and its own shuffle of
/// the sample index ("padding", as pbrt-v4 does for stratified samples), so no two dimensions
/// ever use the same points. Values depend only on (seed, pixel, sample index, dimension), so
/// an image is bit-identical whatever the number of threads.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace boxwood::render {

/// A 2-D sample in [0,1)^2.
struct Vec2f {
    float x = 0, y = 0;
};

/// Which pattern. See parse_sampler_kind / sampler_names.
enum class SamplerKind : std::uint8_t { random, uniform, stratified, halton, hammersley, sobol, r2 };

/// Random-number engine behind `random`: a counter-based hash of (seed, pixel, index,
/// dimension) (default), a PCG32 stream per pixel, or std::mt19937 seeded per pixel.
enum class RngKind : std::uint8_t { counter, pcg, mt19937 };

/// Sampler names in the order of SamplerKind, and the engine names.
std::vector<std::string> sampler_names();
std::vector<std::string> rng_names();
/// Throw InvalidArgument ("unknown sampler 'x' (expected ...)") for an unknown name.
SamplerKind parse_sampler_kind(const std::string& name);
RngKind parse_rng_kind(const std::string& name);
std::string to_string(SamplerKind kind);

/// The sample count a pattern actually uses for a requested `spp` (>= 1): uniform and
/// stratified round up to the next square (10 -> 16), sobol rounds up to the next power of
/// two (10 -> 16, so every pixel gets a full (0,m,2)-net); the others use spp as given.
int effective_spp(SamplerKind kind, int spp);

/// A per-thread sampler. Not thread-safe: clone() one per worker. Call start(x, y, index)
/// before the samples of one pixel sample; then next_2d()/next_1d() walk through dimensions.
/// Samples of one pixel must be started in increasing index order for the stateful engines
/// (random with pcg or mt19937); the stateless patterns may be visited in any order.
class Sampler {
public:
    virtual ~Sampler() = default;
    virtual std::unique_ptr<Sampler> clone() const = 0;

    int samples_per_pixel() const { return spp_; }
    /// True for the stream engines (random with pcg or mt19937), whose values depend on the
    /// order of the calls; false for the patterns whose values depend only on their arguments.
    bool in_order() const { return in_order_; }
    std::uint64_t seed() const { return seed_; }

    /// Begins sample `index` (0 <= index < spp) of pixel (x, y); resets the dimension counter.
    virtual void start(std::uint32_t x, std::uint32_t y, std::uint32_t index) {
        if (x != x_ || y != y_) set_pixel(x, y);  // the pixel's hash is computed once per pixel
        index_ = index;
        dimension_ = 0;
    }
    /// The 2-D point of the current dimension; advances to the next dimension.
    Vec2f next_2d() { return sample_2d(dimension_++); }
    /// One value: the x of the next 2-D dimension.
    float next_1d() { return next_2d().x; }
    /// Advances past a dimension whose value is not needed (e.g. the lens of a pinhole camera):
    /// free for the stateless patterns; the stream engines still draw it, so every later
    /// dimension gets the value it would have had.
    void skip_2d() {
        if (in_order_) (void)sample_2d(dimension_);
        ++dimension_;
    }

    /// The point of 2-D dimension `dimension` for the current pixel and index (dimension 0 =
    /// position in the pixel). Pure for the stateless patterns.
    virtual Vec2f sample_2d(std::uint32_t dimension) = 0;

protected:
    Sampler(int spp, std::uint64_t seed, bool in_order = false) : spp_(spp), seed_(seed), in_order_(in_order) {
        set_pixel(0, 0);
    }
    /// A 64-bit key of (seed, pixel, dimension) for scrambles and shuffles.
    std::uint64_t key(std::uint32_t dimension) const;
    /// Sets the current pixel and its hash (the part of key() that does not depend on the dimension).
    void set_pixel(std::uint32_t x, std::uint32_t y);

    int spp_;
    std::uint64_t seed_;
    bool in_order_;               ///< values are drawn from a stream in order (pcg, mt19937)
    mutable std::uint64_t pixel_key_ = 0;    ///< hash of (seed, x_, y_), computed by key() on demand
    mutable bool pixel_key_valid_ = false;
    std::uint32_t x_ = 0, y_ = 0, index_ = 0, dimension_ = 0;
};

/// Creates a sampler. `spp` is rounded as effective_spp() says. `rng` matters for `random` only.
std::unique_ptr<Sampler> make_sampler(SamplerKind kind, int spp, std::uint64_t seed,
                                      RngKind rng = RngKind::counter);

/// Building blocks, public for the tests that check each pattern against its definition.
namespace detail {
/// Radical inverse of `index` in base `base` (digits mirrored about the point), in [0,1).
double radical_inverse(std::uint32_t base, std::uint64_t index);
/// Bits of the first two Sobol dimensions of `index` (as 0.32 fixed point).
std::uint32_t sobol_bits(std::uint32_t dimension, std::uint32_t index);
/// Owen (nested uniform) scramble of 0.32 fixed-point bits (Laine-Karras / Burley 2020 hash).
std::uint32_t owen_scramble(std::uint32_t bits, std::uint32_t seed);
/// A random permutation of [0, n) indexed by `i`, keyed by `seed` (Kensler 2013).
std::uint32_t permute(std::uint32_t i, std::uint32_t n, std::uint32_t seed);
/// A good 64-bit mix (splitmix64 finaliser).
std::uint64_t mix64(std::uint64_t x);
/// 32-bit integer to a float in [0,1) (top 24 bits).
inline float to_unit(std::uint32_t bits) { return float(bits >> 8) * 0x1p-24f; }
/// R2 constants: 1/g and 1/g^2 for the plastic number g (Roberts 2018).
inline constexpr double r2_a1 = 0.7548776662466927600495;
inline constexpr double r2_a2 = 0.5698402909980532659114;
}  // namespace detail

}  // namespace boxwood::render
