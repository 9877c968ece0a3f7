#pragma once
/// Helpers for the CLI suites: shell quoting, one-line checks, and raw .rays/.hits/.occ files
/// written and read byte by byte from DESIGN.md s.4 (independent of boxwood_io, which the CLI
/// itself uses, so the tests check the format rather than the library against itself).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "boxwood/core/ray.h"
#include "boxwood/core/vec3.h"
#include "synthetic.h"  // camera_rays
#include "test_support.h"

namespace boxwood::test {

/// `text` in single quotes for the shell.
inline std::string quoted(const std::string& text) {
    std::string out = "'";
    for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

/// True when `text` is exactly one non-empty line ending in '\n'.
inline bool is_one_line(const std::string& text) {
    return text.size() > 1 && text.back() == '\n' && text.find('\n') == text.size() - 1 &&
           text.find('\r') == std::string::npos;
}

/// True when `text` contains the number `n` not as part of a longer number.
inline bool contains_number(const std::string& text, long n) {
    return std::regex_search(text, std::regex("(^|[^0-9])" + std::to_string(n) + "([^0-9]|$)"));
}

/// The whole file as bytes ("" if it cannot be read).
inline std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

/// Writes rays as little-endian float32 ox oy oz tmin dx dy dz tmax (x86 is little-endian).
inline void write_rays_file(const std::string& path, const std::vector<Ray>& rays) {
    std::string bytes(rays.size() * 32, '\0');
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const float record[8] = {rays[i].org.x, rays[i].org.y, rays[i].org.z, rays[i].tmin,
                                 rays[i].dir.x, rays[i].dir.y, rays[i].dir.z, rays[i].tmax};
        std::memcpy(&bytes[32 * i], record, 32);
    }
    write_file(path, bytes);
}

/// Reads a .hits file: 16 bytes per ray (float t, uint32 prim, float u, float v).
inline std::vector<Hit> read_hits_file(const std::string& path) {
    const std::string bytes = read_bytes(path);
    std::vector<Hit> hits(bytes.size() / 16);
    for (std::size_t i = 0; i < hits.size(); ++i) {
        std::memcpy(&hits[i].t, &bytes[16 * i], 4);
        std::memcpy(&hits[i].prim, &bytes[16 * i + 4], 4);
        std::memcpy(&hits[i].u, &bytes[16 * i + 8], 4);
        std::memcpy(&hits[i].v, &bytes[16 * i + 12], 4);
    }
    return hits;
}


}  // namespace boxwood::test
