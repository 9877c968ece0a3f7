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

/// Primary rays of a pinhole camera (vertical fov in degrees), row 0 at the top, through pixel
/// centres, row-major.
inline std::vector<Ray> camera_rays(Vec3 eye, Vec3 target, Vec3 up, float fov_deg, int width, int height) {
    const Vec3 forward = normalize(target - eye);
    const Vec3 right = normalize(cross(forward, up));
    const Vec3 true_up = cross(right, forward);
    const float tan_half = std::tan(fov_deg * 3.14159265358979f / 360.0f);
    const float aspect = float(width) / float(height);
    std::vector<Ray> rays;
    rays.reserve(std::size_t(width) * std::size_t(height));
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float sx = (2.0f * (float(x) + 0.5f) / float(width) - 1.0f) * tan_half * aspect;
            const float sy = (1.0f - 2.0f * (float(y) + 0.5f) / float(height)) * tan_half;
            Ray ray;
            ray.org = eye;
            ray.dir = normalize(forward + right * sx + true_up * sy);
            rays.push_back(ray);
        }
    return rays;
}

}  // namespace boxwood::test
