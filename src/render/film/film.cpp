#include "boxwood/render/film/film.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "boxwood/core/error.h"
#include "boxwood/io/image.h"

namespace boxwood::render {

Film::Film(int w, int h, bool keep_variance) : width(w), height(h) {
    const std::size_t n = std::size_t(w) * std::size_t(h);
    rgb.assign(3 * n, 0.0f);
    if (keep_variance) variance.assign(n, 0.0f);
    done.assign(n, 0);
}

ToneMap parse_tone_map(const std::string& name) {
    if (name == "clamp") return ToneMap::clamp;
    if (name == "reinhard") return ToneMap::reinhard;
    if (name == "aces") return ToneMap::aces;
    throw InvalidArgument("--tonemap " + name + ": unknown tone map (expected clamp, reinhard, aces)");
}

namespace {

float srgb_encode(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

std::uint8_t to_byte(float v) {
    if (!(v >= 0.0f)) return 0;
    return std::uint8_t(std::min(255.0f, std::floor(v * 255.0f + 0.5f)));
}

float tone(float v, ToneMap map) {
    if (!(v > 0.0f)) return 0.0f;
    switch (map) {
    case ToneMap::clamp: return std::min(v, 1.0f);
    case ToneMap::reinhard: return v / (1.0f + v);
    case ToneMap::aces:  // Narkowicz 2015 fit of the ACES filmic curve
        return std::clamp(v * (2.51f * v + 0.03f) / (v * (2.43f * v + 0.59f) + 0.14f), 0.0f, 1.0f);
    }
    return v;
}

}  // namespace

Vec3 turbo(float t) {
    t = std::clamp(t, 0.0f, 1.0f);
    const float t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
    const float r = 0.13572138f + 4.61539260f * t - 42.66032258f * t2 + 132.13108234f * t3 - 152.94239396f * t4 + 59.28637943f * t5;
    const float g = 0.09140261f + 2.19418839f * t + 4.84296658f * t2 - 14.18503333f * t3 + 4.27729857f * t4 + 2.82956604f * t5;
    const float b = 0.10667330f + 12.64194608f * t - 60.58204836f * t2 + 110.36276771f * t3 - 89.90310912f * t4 + 27.34824973f * t5;
    return {std::clamp(r, 0.0f, 1.0f), std::clamp(g, 0.0f, 1.0f), std::clamp(b, 0.0f, 1.0f)};
}

DisplayRange display_range(const Film& film, DisplayMode mode) {
    DisplayRange range;
    if (mode != DisplayMode::depth && mode != DisplayMode::heatmap) return range;
    bool any = false;
    const std::size_t n = std::size_t(film.width) * std::size_t(film.height);
    for (std::size_t i = 0; i < n; ++i) {
        const float v = film.rgb[3 * i];
        if (!(v > 0.0f) || !std::isfinite(v)) continue;  // misses stay black and out of the scale
        range.lo = any ? std::min(range.lo, v) : v;
        range.hi = any ? std::max(range.hi, v) : v;
        any = true;
    }
    if (mode == DisplayMode::depth) range.lo = 0.0f;
    return range;
}

std::vector<std::uint8_t> to_display_bytes(const Film& film, const DisplayOptions& options, DisplayRange* range_out) {
    const std::size_t n = std::size_t(film.width) * std::size_t(film.height);
    std::vector<std::uint8_t> bytes(3 * n);
    const DisplayRange range = display_range(film, options.mode);
    if (range_out) *range_out = range;
    const float scale = std::exp2(options.exposure_ev);
    for (std::size_t i = 0; i < n; ++i) {
        const float* v = &film.rgb[3 * i];
        float out[3] = {0, 0, 0};
        switch (options.mode) {
        case DisplayMode::radiance:
            for (int c = 0; c < 3; ++c) out[c] = srgb_encode(tone(v[c] * scale, options.tone_map));
            break;
        case DisplayMode::fraction:
            for (int c = 0; c < 3; ++c) out[c] = srgb_encode(v[c]);
            break;
        case DisplayMode::normals:
            if (v[0] != 0.0f || v[1] != 0.0f || v[2] != 0.0f)
                for (int c = 0; c < 3; ++c) out[c] = 0.5f * (v[c] + 1.0f);
            break;
        case DisplayMode::depth:
            if (v[0] > 0.0f && range.hi > 0.0f)
                for (float& o : out) o = v[0] / range.hi;
            break;
        case DisplayMode::heatmap:
            if (v[0] > 0.0f) {
                const float t = range.hi > range.lo ? (v[0] - range.lo) / (range.hi - range.lo) : 1.0f;
                const Vec3 c = turbo(t);
                out[0] = c.x;
                out[1] = c.y;
                out[2] = c.z;
            }
            break;
        }
        for (int c = 0; c < 3; ++c) bytes[3 * i + std::size_t(c)] = to_byte(out[c]);
    }
    return bytes;
}

namespace {
std::string lower_extension(const std::string& path) {
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
    std::string ext = path.substr(dot + 1);
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext;
}
}  // namespace

bool is_supported_image_path(const std::string& path) {
    const std::string ext = lower_extension(path);
    return ext == "png" || ext == "exr";
}

void write_film(const Film& film, const std::string& path, const DisplayOptions& options) {
    const std::string ext = lower_extension(path);
    if (ext == "png") {
        write_png(path, film.width, film.height, to_display_bytes(film, options));
    } else if (ext == "exr") {
        const std::size_t n = std::size_t(film.width) * std::size_t(film.height);
        std::vector<float> planes[3];
        for (int c = 0; c < 3; ++c) {
            planes[c].resize(n);
            for (std::size_t i = 0; i < n; ++i) planes[c][i] = film.rgb[3 * i + std::size_t(c)];
        }
        std::vector<ImageChannel> channels = {{"R", planes[0]}, {"G", planes[1]}, {"B", planes[2]}};
        if (!film.variance.empty()) channels.push_back({"variance", film.variance});
        write_exr(path, film.width, film.height, channels);
    } else {
        throw InvalidArgument("-o " + path + ": unknown image format (expected .png or .exr)");
    }
}

}  // namespace boxwood::render
