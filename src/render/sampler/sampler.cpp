// The seven sample patterns (see sampler.h). References: Kensler 2013, "Correlated
// Multi-Jittered Sampling" (permute); Burley 2020, "Practical Hash-based Owen Scrambling"
// (Sobol + Owen); Roberts 2018, "The Unreasonable Effectiveness of Quasirandom Sequences" (R2);
// pbrt-v4 section 8 (padded 2-D patterns for the dimensions beyond the pixel).
#include "boxwood/render/sampler/sampler.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <type_traits>

#include "boxwood/core/error.h"
#include "boxwood/core/strings.h"

namespace boxwood::render {

namespace detail {

std::uint64_t mix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

double radical_inverse(std::uint32_t base, std::uint64_t index) {
    const double inv_base = 1.0 / base;
    double inv = inv_base, result = 0.0;
    while (index) {
        result += double(index % base) * inv;
        index /= base;
        inv *= inv_base;
    }
    return result;
}

namespace {
std::uint32_t reverse_bits(std::uint32_t x) {
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}
/// Each step flips bit k by a function of the bits below it, so in the bit-reversed domain it
/// is an Owen scramble (digit k flipped by a function of the more significant digits).
std::uint32_t laine_karras(std::uint32_t x, std::uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}
}  // namespace

std::uint32_t sobol_bits(std::uint32_t dimension, std::uint32_t index) {
    if (dimension == 0) return reverse_bits(index);  // van der Corput
    // Second Sobol dimension (primitive polynomial x + 1): v_{k+1} = v_k ^ (v_k >> 1).
    std::uint32_t v = 1u << 31, r = 0;
    for (; index; index >>= 1, v ^= v >> 1)
        if (index & 1u) r ^= v;
    return r;
}

std::uint32_t owen_scramble(std::uint32_t bits, std::uint32_t seed) {
    return reverse_bits(laine_karras(reverse_bits(bits), seed));
}

std::uint32_t permute(std::uint32_t i, std::uint32_t l, std::uint32_t p) {
    if (l <= 1) return 0;
    std::uint32_t w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {  // cycle-walk a hashed permutation of [0, w] until it lands in [0, l)
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3fu;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1u | p >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
    } while (i >= l);
    return (i + p) % l;
}

}  // namespace detail

using namespace detail;

namespace {

constexpr float one_minus_epsilon = 0x1.fffffep-1f;
float unit(double v) { return std::min(float(v), one_minus_epsilon); }
double frac(double v) { return v - std::floor(v); }

/// Shuffled index for padded dimensions: dimension 0 keeps the pattern's own order.
std::uint32_t padded_index(std::uint32_t index, std::uint32_t dimension, int spp, std::uint64_t key) {
    return dimension == 0 ? index : permute(index, std::uint32_t(spp), std::uint32_t(key >> 32));
}

class CounterRandom final : public Sampler {
public:
    CounterRandom(int spp, std::uint64_t seed) : Sampler(spp, seed) {}
    std::unique_ptr<Sampler> clone() const override { return std::make_unique<CounterRandom>(*this); }
    Vec2f sample_2d(std::uint32_t dimension) override {
        const std::uint64_t h = mix64(key(dimension) ^ mix64(index_ + 0x632be59bd9b4e019ull));
        return {to_unit(std::uint32_t(h >> 32)), to_unit(std::uint32_t(h))};
    }
};

/// PCG32 (O'Neill 2014): one stream per pixel, consumed in order.
struct Pcg32 {
    std::uint64_t state = 0, inc = 1;
    void seed(std::uint64_t initstate, std::uint64_t sequence) {
        state = 0;
        inc = (sequence << 1) | 1u;
        next();
        state += initstate;
        next();
    }
    std::uint32_t next() {
        const std::uint64_t old = state;
        state = old * 6364136223846793005ull + inc;
        const auto shifted = std::uint32_t(((old >> 18u) ^ old) >> 27u);
        const auto rot = std::uint32_t(old >> 59u);
        return (shifted >> rot) | (shifted << ((-rot) & 31));
    }
};

/// `random` with a stateful engine: reseeded per pixel, values drawn in order, so the image is
/// still deterministic (one thread renders a whole pixel, samples in index order).
template <typename Engine>
class StreamRandom final : public Sampler {
public:
    StreamRandom(int spp, std::uint64_t seed) : Sampler(spp, seed, true) {}
    std::unique_ptr<Sampler> clone() const override { return std::make_unique<StreamRandom>(*this); }
    void start(std::uint32_t x, std::uint32_t y, std::uint32_t index) override {
        const bool new_pixel = !started_ || x != x_ || y != y_ || index <= index_;
        Sampler::start(x, y, index);
        started_ = true;
        if (!new_pixel) return;
        const std::uint64_t k = key(0xffffffffu);
        if constexpr (std::is_same_v<Engine, Pcg32>) engine_.seed(k, mix64(k));
        else engine_.seed(std::uint32_t(k ^ (k >> 32)));
    }
    Vec2f sample_2d(std::uint32_t) override {
        const std::uint32_t a = std::uint32_t(engine_()), b = std::uint32_t(engine_());
        return {to_unit(a), to_unit(b)};
    }

private:
    struct PcgEngine : Pcg32 {
        std::uint32_t operator()() { return next(); }
    };
    std::conditional_t<std::is_same_v<Engine, Pcg32>, PcgEngine, Engine> engine_;
    bool started_ = false;
};

class Uniform final : public Sampler {
public:
    Uniform(int spp, std::uint64_t seed, bool jitter) : Sampler(spp, seed), jitter_(jitter) {
        n_ = std::uint32_t(std::lround(std::sqrt(double(spp))));
    }
    std::unique_ptr<Sampler> clone() const override { return std::make_unique<Uniform>(*this); }
    Vec2f sample_2d(std::uint32_t dimension) override {
        if (dimension == 0 && !jitter_) {  // the pixel's own grid needs no hash
            const double x = (index_ % n_ + 0.5) / n_, y = (index_ / n_ + 0.5) / n_;
            return {unit(x), unit(y)};
        }
        const std::uint64_t k = key(dimension);
        const std::uint32_t cell = padded_index(index_, dimension, spp_, k);
        const double cx = cell % n_, cy = cell / n_;
        double jx = 0.5, jy = 0.5;
        if (jitter_) {
            const std::uint64_t h = mix64(k ^ mix64(index_ + 1));
            jx = to_unit(std::uint32_t(h >> 32));
            jy = to_unit(std::uint32_t(h));
        }
        double x = (cx + jx) / n_, y = (cy + jy) / n_;
        if (!jitter_ && dimension != 0) {  // padded grid: shift it as a whole (toroidally)
            x = frac(x + to_unit(std::uint32_t(k)));
            y = frac(y + to_unit(std::uint32_t(k >> 32) ^ 0x5bd1e995u));
        }
        return {unit(x), unit(y)};
    }

private:
    bool jitter_;
    std::uint32_t n_;
};

class Halton final : public Sampler {
public:
    Halton(int spp, std::uint64_t seed) : Sampler(spp, seed) {}
    std::unique_ptr<Sampler> clone() const override { return std::make_unique<Halton>(*this); }
    Vec2f sample_2d(std::uint32_t dimension) override {
        // Bases 2 and 3, randomised by a Cranley-Patterson shift per (pixel, dimension).
        const std::uint64_t k = key(dimension);
        const std::uint32_t i = padded_index(index_, dimension, spp_, k);
        return {unit(frac(radical_inverse(2, i) + to_unit(std::uint32_t(k)))),
                unit(frac(radical_inverse(3, i) + to_unit(std::uint32_t(mix64(k)))))};
    }
};

class Hammersley final : public Sampler {
public:
    Hammersley(int spp, std::uint64_t seed) : Sampler(spp, seed) {}
    std::unique_ptr<Sampler> clone() const override { return std::make_unique<Hammersley>(*this); }
    Vec2f sample_2d(std::uint32_t dimension) override {
        // (i/N, radical inverse base 2), both randomised per (seed, pixel, dimension): y by a
        // random digital (XOR) shift; x by one too when N = 2^m (i/N is then the m-bit fixed
        // point i << (32 - m)), so the (0,m,2)-net property is kept, else by a toroidal
        // (Cranley-Patterson) shift, which keeps one point per column of width 1/N. Without
        // the x shift every trial would put its points on the same columns i/N: a pattern
        // varying along x only would see no variance across seeds, only a fixed bias.
        const std::uint64_t k = key(dimension);
        const std::uint32_t i = padded_index(index_, dimension, spp_, k);
        const auto shift_x = std::uint32_t(mix64(k));
        float x;
        if (std::has_single_bit(std::uint32_t(spp_))) {
            const int m = std::countr_zero(std::uint32_t(spp_));
            x = to_unit((m == 0 ? 0u : i << (32 - m)) ^ shift_x);
        } else {
            x = unit(frac(double(i) / spp_ + to_unit(shift_x)));
        }
        return {x, to_unit(sobol_bits(0, i) ^ std::uint32_t(k))};
    }
};

class Sobol final : public Sampler {
public:
    Sobol(int spp, std::uint64_t seed) : Sampler(spp, seed) {}
    std::unique_ptr<Sampler> clone() const override { return std::make_unique<Sobol>(*this); }
    Vec2f sample_2d(std::uint32_t dimension) override {
        // Burley 2020: Owen-scrambled 2-D Sobol; padded dimensions shuffle the index by a
        // nested uniform scramble, which keeps every power-of-two prefix a (0,m,2)-net.
        const std::uint64_t k = key(dimension);
        const std::uint32_t i = dimension == 0 ? index_ : owen_scramble(index_, std::uint32_t(k >> 32));
        const auto h = std::uint32_t(mix64(k));
        return {to_unit(owen_scramble(sobol_bits(0, i), std::uint32_t(k))),
                to_unit(owen_scramble(sobol_bits(1, i), h))};
    }
};

class R2 final : public Sampler {
public:
    R2(int spp, std::uint64_t seed) : Sampler(spp, seed) {}
    std::unique_ptr<Sampler> clone() const override { return std::make_unique<R2>(*this); }
    Vec2f sample_2d(std::uint32_t dimension) override {
        // x_n = frac(s + n * (1/g, 1/g^2)) with a random shift s per (pixel, dimension).
        const std::uint64_t k = key(dimension);
        const std::uint32_t i = padded_index(index_, dimension, spp_, k);
        return {unit(frac(to_unit(std::uint32_t(k)) + double(i) * r2_a1)),
                unit(frac(to_unit(std::uint32_t(mix64(k))) + double(i) * r2_a2))};
    }
};

}  // namespace

void Sampler::set_pixel(std::uint32_t x, std::uint32_t y) {
    x_ = x;
    y_ = y;
    pixel_key_valid_ = false;  // hashed on first use: a pixel-centre grid never needs it
}

std::uint64_t Sampler::key(std::uint32_t dimension) const {
    if (!pixel_key_valid_) {
        pixel_key_ = mix64(seed_ ^ mix64((std::uint64_t(x_) << 32) | y_));
        pixel_key_valid_ = true;
    }
    return mix64(pixel_key_ + dimension);
}

std::vector<std::string> sampler_names() {
    return {"random", "uniform", "stratified", "halton", "hammersley", "sobol", "r2"};
}
std::vector<std::string> rng_names() { return {"counter", "pcg", "mt19937"}; }

SamplerKind parse_sampler_kind(const std::string& name) {
    const auto names = sampler_names();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return SamplerKind(i);
    throw InvalidArgument("unknown sampler '" + name + "' (expected " + join_names(names) + ")");
}

RngKind parse_rng_kind(const std::string& name) {
    const auto names = rng_names();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return RngKind(i);
    throw InvalidArgument("unknown random engine '" + name + "' (expected " + join_names(names) + ")");
}

std::string to_string(SamplerKind kind) { return sampler_names()[std::size_t(kind)]; }

int effective_spp(SamplerKind kind, int spp) {
    if (spp < 1) throw InvalidArgument("samples per pixel must be >= 1, got " + std::to_string(spp));
    if (kind == SamplerKind::uniform || kind == SamplerKind::stratified) {
        auto n = int(std::ceil(std::sqrt(double(spp)) - 1e-9));
        return n * n;
    }
    if (kind == SamplerKind::sobol) return int(std::bit_ceil(std::uint32_t(spp)));
    return spp;
}

std::unique_ptr<Sampler> make_sampler(SamplerKind kind, int spp, std::uint64_t seed, RngKind rng) {
    spp = effective_spp(kind, spp);
    switch (kind) {
    case SamplerKind::random:
        if (rng == RngKind::pcg) return std::make_unique<StreamRandom<Pcg32>>(spp, seed);
        if (rng == RngKind::mt19937) return std::make_unique<StreamRandom<std::mt19937>>(spp, seed);
        return std::make_unique<CounterRandom>(spp, seed);
    case SamplerKind::uniform: return std::make_unique<Uniform>(spp, seed, false);
    case SamplerKind::stratified: return std::make_unique<Uniform>(spp, seed, true);
    case SamplerKind::halton: return std::make_unique<Halton>(spp, seed);
    case SamplerKind::hammersley: return std::make_unique<Hammersley>(spp, seed);
    case SamplerKind::sobol: return std::make_unique<Sobol>(spp, seed);
    case SamplerKind::r2: return std::make_unique<R2>(spp, seed);
    }
    throw InvalidArgument("unknown sampler");
}

}  // namespace boxwood::render
