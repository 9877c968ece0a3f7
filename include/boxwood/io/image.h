#pragma once
/// \file image.h
/// Image output: 8-bit RGB PNG and float32 OpenEXR, both written atomically (a temporary file
/// in the destination's folder, then rename), so a reader never sees half a file.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace boxwood {

/// One float32 channel of width x height values, row 0 at the top.
struct ImageChannel {
    std::string name;  ///< e.g. "R", "G", "B", "variance"
    std::span<const float> values;
};

/// Writes 8-bit RGB (3 bytes per pixel, rows top to bottom) as PNG. Throws IoError naming the file.
void write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb);
/// Writes one float32 channel as a little-endian greyscale PFM (rows stored bottom-up, as the
/// format says), atomically. Throws IoError.
void write_pfm(const std::string& path, int width, int height, std::span<const float> values);
/// Writes float32 channels as a ZIP-compressed scanline OpenEXR. Throws IoError.
void write_exr(const std::string& path, int width, int height, const std::vector<ImageChannel>& channels);

}  // namespace boxwood
