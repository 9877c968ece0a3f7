#pragma once
/// \file film.h
/// The film: per-pixel box-filtered estimates (the mean of the pixel's samples), an optional
/// variance channel, and their conversion to PNG bytes or EXR channels.
#include <cstdint>
#include <string>
#include <vector>

#include "boxwood/core/vec3.h"

namespace boxwood::render {

/// Width x height pixel estimates, row 0 at the top.
struct Film {
    int width = 0, height = 0;
    std::vector<float> rgb;            ///< 3 floats per pixel: the mean of the samples (box filter)
    std::vector<float> variance;       ///< per pixel: variance of the mean of the luminance, or empty
    std::vector<std::uint8_t> done;    ///< per pixel: 1 once all its samples are in
    std::vector<float> spp_map;        ///< per pixel: samples taken (adaptive sampling), or empty

    Film() = default;
    Film(int w, int h, bool keep_variance);
    Vec3 pixel(int x, int y) const {
        const std::size_t i = 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};

/// How film values become display values for PNG (EXR always gets the linear values).
enum class DisplayMode : std::uint8_t {
    radiance,  ///< path: exposure, tone map, sRGB encoding
    fraction,  ///< ao: value in [0,1], sRGB encoding, no tone map
    normals,   ///< normals: (n + 1) / 2 stored directly
    depth,     ///< depth: distance / (largest distance in the image), stored directly; misses black
    heatmap,   ///< heatmap: channel 0 (nodes + triangles) colour-mapped over [min, max] of hit pixels
};

enum class ToneMap : std::uint8_t { clamp, reinhard, aces };
ToneMap parse_tone_map(const std::string& name);  ///< clamp|reinhard|aces; InvalidArgument otherwise

struct DisplayOptions {
    DisplayMode mode = DisplayMode::radiance;
    ToneMap tone_map = ToneMap::aces;
    float exposure_ev = 0.0f;  ///< radiance is multiplied by 2^exposure_ev before the tone map
};

/// The range a PNG's scale covers (depth: 0..max distance; heatmap: min..max count).
struct DisplayRange {
    float lo = 0.0f, hi = 0.0f;
};

/// 8-bit sRGB bytes (3 per pixel) for a PNG; `range` receives the scale used (depth, heatmap).
std::vector<std::uint8_t> to_display_bytes(const Film& film, const DisplayOptions& options, DisplayRange* range = nullptr);

/// The scale a heatmap or depth film would use, without converting.
DisplayRange display_range(const Film& film, DisplayMode mode);

/// Writes the film: .png (display bytes) or .exr (linear float32 R, G, B, plus "variance" when
/// the film has it), atomically. Throws InvalidArgument for another extension, IoError on failure.
void write_film(const Film& film, const std::string& path, const DisplayOptions& options);

/// True when `path` ends in .png or .exr (case-insensitive).
bool is_supported_image_path(const std::string& path);

/// Colour map for heatmaps (Google's Turbo, polynomial fit), t in [0,1].
Vec3 turbo(float t);

}  // namespace boxwood::render
