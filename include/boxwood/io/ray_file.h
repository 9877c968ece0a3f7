#pragma once
/// \file ray_file.h
/// Binary ray, hit and occlusion files (DESIGN.md s.4). All little-endian, no header.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "boxwood/core/ray.h"

namespace boxwood {

/// Reads a .rays file (32 bytes per ray). Throws IoError if unreadable, ParseError if the size
/// is not a multiple of 32.
std::vector<Ray> read_rays(const std::string& path);
/// Writes rays in .rays layout.
void write_rays(const std::string& path, std::span<const Ray> rays);
/// Writes a .hits file (16 bytes per ray), atomically: to a temporary file, then renamed.
void write_hits(const std::string& path, std::span<const Hit> hits);
/// Reads a .hits file.
std::vector<Hit> read_hits(const std::string& path);
/// Writes a .occ file (1 byte per ray: 1 occluded, 0 not), atomically.
void write_occlusion(const std::string& path, std::span<const std::uint8_t> occluded);

}  // namespace boxwood
