#include "workloads.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "bench_harness.h"
#include "boxwood/core/error.h"

namespace boxwood::bench {

namespace {

constexpr float pi = 3.14159265358979f;

/// splitmix64: a stateless hash good enough to seed one ray's random numbers.
std::uint64_t mix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

/// A float in [0, 1) from the top 24 bits.
float unit_float(std::uint64_t bits) { return float(bits >> 40) * 0x1p-24f; }

/// The hit point of `ray` at t.
Vec3 hit_point(const Ray& ray, float t) { return ray.org + ray.dir * t; }

}  // namespace

std::string light_rule() {
    return "point light at (centre.x, bounds.hi.y + 0.5 * diagonal, centre.z): above the centre of "
           "the scene bounds, half a bounds diagonal over the top (+y is up in every shared scene)";
}

Vec3 default_light(const BBox& bounds) {
    const Vec3 c = bounds.center();
    return {c.x, bounds.hi.y + 0.5f * length(bounds.extent()), c.z};
}

Camera framing_camera(const BBox& bounds) {
    Camera camera;
    camera.fov_deg = 40.0f;
    camera.target = bounds.center();
    const float radius = std::max(0.5f * length(bounds.extent()), 1e-6f);
    const float distance = 1.1f * radius / std::sin(camera.fov_deg * pi / 360.0f);
    camera.eye = camera.target + normalize(Vec3{0.0f, 0.3f, 1.0f}) * distance;
    return camera;
}

std::vector<Ray> make_primary_rays(const Camera& camera, int width, int height) {
    const Vec3 forward = normalize(camera.target - camera.eye);
    const Vec3 right = normalize(cross(forward, camera.up));
    const Vec3 up = cross(right, forward);
    const float tan_half = std::tan(camera.fov_deg * pi / 360.0f);
    const float aspect = float(width) / float(height);
    std::vector<Ray> rays;
    rays.reserve(std::size_t(width) * std::size_t(height));
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            // Pixel centres at +0.5 (DESIGN.md s.3), row 0 at the top.
            const float sx = (2.0f * (float(x) + 0.5f) / float(width) - 1.0f) * tan_half * aspect;
            const float sy = (1.0f - 2.0f * (float(y) + 0.5f) / float(height)) * tan_half;
            rays.push_back({camera.eye, 0.0f, normalize(forward + right * sx + up * sy), infinity});
        }
    return rays;
}

std::vector<Ray> make_diffuse_rays(std::span<const Triangle> triangles, std::span<const Ray> primary,
                                   std::span<const Hit> hits, float tmin, std::uint64_t seed) {
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < primary.size(); ++i) {
        if (!hits[i].is_hit()) continue;
        const Triangle& tri = triangles[hits[i].prim];
        // Geometric normal, flipped to face the incoming ray (diffuse surfaces are two-sided).
        Vec3 n = normalize(cross(tri.p1 - tri.p0, tri.p2 - tri.p0));
        if (dot(n, primary[i].dir) > 0.0f) n = -n;
        // Cosine-weighted about n (Malley: a uniform disk point lifted onto the hemisphere).
        const std::uint64_t bits = mix64(seed ^ mix64(i));
        const float r = std::sqrt(unit_float(bits)), phi = 2.0f * pi * unit_float(mix64(bits));
        const Vec3 a = std::fabs(n.x) > 0.9f ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
        const Vec3 b1 = normalize(cross(a, n)), b2 = cross(n, b1);
        const Vec3 d = b1 * (r * std::cos(phi)) + b2 * (r * std::sin(phi)) +
                       n * std::sqrt(std::max(0.0f, 1.0f - r * r));
        rays.push_back({hit_point(primary[i], hits[i].t), tmin, normalize(d), infinity});
    }
    return rays;
}

std::vector<Ray> make_shadow_rays(std::span<const Ray> primary, std::span<const Hit> hits, Vec3 light,
                                  float tmin) {
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < primary.size(); ++i) {
        if (!hits[i].is_hit()) continue;
        const Vec3 p = hit_point(primary[i], hits[i].t);
        const Vec3 to_light = light - p;
        const float distance = length(to_light);
        if (!(distance > tmin)) continue;  // the light sits on the surface: no segment to test
        rays.push_back({p, tmin, to_light / distance, distance});
    }
    return rays;
}

std::vector<Triangle> make_synthetic_triangles(std::uint64_t n, std::uint64_t seed) {
    std::vector<Triangle> tris(n);
    const float size = 2.0f / std::cbrt(float(std::max<std::uint64_t>(n, 1)));
    for (std::uint64_t i = 0; i < n; ++i) {
        std::uint64_t s = mix64(seed ^ mix64(i));
        auto next = [&] {
            s = mix64(s);
            return unit_float(s);
        };
        const Vec3 c{next(), next(), next()};
        auto corner = [&] { return c + Vec3{next() - 0.5f, next() - 0.5f, next() - 0.5f} * size; };
        tris[i] = {corner(), corner(), corner()};
    }
    return tris;
}

std::vector<std::uint32_t> spaced_indices(std::size_t n, std::size_t max_count) {
    std::vector<std::uint32_t> out;
    if (n == 0 || max_count == 0) return out;
    const std::size_t count = std::min(n, max_count);
    out.reserve(count);
    for (std::size_t k = 0; k < count; ++k) out.push_back(std::uint32_t(k * n / count));
    return out;
}

std::vector<std::uint32_t> packet_groups(const Workload& w, int lanes) {
    std::vector<std::uint32_t> groups;
    const int tile_h = lanes / 4;
    if (w.width > 0 && w.height > 0 && std::size_t(w.width) * std::size_t(w.height) == w.rays.size()) {
        for (int ty = 0; ty < w.height; ty += tile_h)
            for (int tx = 0; tx < w.width; tx += 4)
                for (int dy = 0; dy < tile_h; ++dy)
                    for (int dx = 0; dx < 4; ++dx) {
                        const int x = tx + dx, y = ty + dy;
                        groups.push_back(x < w.width && y < w.height ? std::uint32_t(y * w.width + x) : no_ray);
                    }
    } else {
        for (std::size_t i = 0; i < w.rays.size(); ++i) groups.push_back(std::uint32_t(i));
        while (groups.size() % std::size_t(lanes)) groups.push_back(no_ray);
    }
    return groups;
}

}  // namespace boxwood::bench
