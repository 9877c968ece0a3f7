#include "synthetic.h"

#include <array>
#include <cmath>
#include <map>
#include <random>

namespace boxwood::test {

namespace {

Vec3 random_unit(std::mt19937& rng) {
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (;;) {
        Vec3 v{g(rng), g(rng), g(rng)};
        float len = length(v);
        if (len > 1e-6f) return v / len;
    }
}

Vec3 random_in(const BBox& box, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Vec3 e = box.extent();
    return {box.lo.x + u(rng) * e.x, box.lo.y + u(rng) * e.y, box.lo.z + u(rng) * e.z};
}

}  // namespace

BBox bounds_of(const std::vector<Triangle>& tris) {
    BBox b;
    for (const auto& t : tris) b.extend(t.bounds());
    if (b.is_empty()) b = {{-1, -1, -1}, {1, 1, 1}};
    return b;
}

std::vector<Triangle> random_soup(std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Triangle> tris;
    for (std::size_t i = 0; i < n; ++i) {
        Vec3 c{u(rng), u(rng), u(rng)};
        float size = std::pow(10.0f, -3.0f + 2.5f * u(rng));
        tris.push_back({c + random_unit(rng) * size, c + random_unit(rng) * size, c + random_unit(rng) * size});
    }
    return tris;
}

std::vector<Triangle> axis_aligned_quads(int per_axis) {
    std::vector<Triangle> tris;
    auto quad = [&](Vec3 o, Vec3 a, Vec3 b) {
        tris.push_back({o, o + a, o + a + b});
        tris.push_back({o, o + a + b, o + b});
    };
    for (int i = 0; i < per_axis; ++i)
        for (int j = 0; j < per_axis; ++j) {
            float fi = float(i), fj = float(j);
            quad({fi * 2.0f, fj * 2.0f, 0.0f}, {1, 0, 0}, {0, 1, 0});        // z = 0 plane
            quad({fi * 2.0f, -3.0f, fj * 2.0f}, {1, 0, 0}, {0, 0, 1});       // y = -3 plane
            quad({-3.0f, fi * 2.0f, fj * 2.0f + 0.5f}, {0, 1, 0}, {0, 0, 1});  // x = -3 plane
        }
    return tris;
}

std::vector<Triangle> closed_sphere(Vec3 center, float radius, int subdivisions) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v) p = normalize(p);
    std::vector<std::array<std::uint32_t, 3>> f = {
        {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (int s = 0; s < subdivisions; ++s) {
        // Shared midpoints keep the mesh closed: each edge gets one new vertex.
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back(normalize((v[a] + v[b]) * 0.5f));
            return mid[key] = std::uint32_t(v.size() - 1);
        };
        std::vector<std::array<std::uint32_t, 3>> next;
        for (auto [a, b, c] : f) {
            auto ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            next.push_back({a, ab, ca});
            next.push_back({b, bc, ab});
            next.push_back({c, ca, bc});
            next.push_back({ab, bc, ca});
        }
        f = std::move(next);
    }
    std::vector<Triangle> tris;
    for (auto [a, b, c] : f) tris.push_back({center + v[a] * radius, center + v[b] * radius, center + v[c] * radius});
    return tris;
}

std::vector<Triangle> hostile_triangles(std::uint32_t seed) {
    std::vector<Triangle> tris = random_soup(200, seed);
    std::mt19937 rng(seed + 1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < 50; ++i) {
        Vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
        tris.push_back({a, a, b});                        // repeated vertex: zero area
        tris.push_back({a, (a + b) * 0.5f, b});           // collinear (maybe not exactly)
        tris.push_back({a, a, a});                        // a point
        tris.push_back({a, b, b + Vec3{1e-6f, 0, 0}});    // sliver
        tris.push_back({a, b, a + Vec3{0, 1e-7f, 1e-7f}});  // thinner sliver
    }
    // Huge triangles that span far beyond the scene, and ones with big coordinates.
    tris.push_back({{-1e6f, -1e6f, 0.5f}, {1e6f, -1e6f, 0.5f}, {0, 1e6f, 0.5f}});
    tris.push_back({{0.25f, -1e7f, -1e7f}, {0.25f, 1e7f, -1e7f}, {0.25f, 0, 1e7f}});
    tris.push_back({{1e30f, 1e30f, 1e30f}, {-1e30f, 1e30f, 1e30f}, {0, -1e30f, 1e30f}});
    // Identical centroids: many triangles around one point.
    for (int i = 0; i < 40; ++i) {
        Vec3 d = random_unit(rng) * 0.01f, e = random_unit(rng) * 0.01f;
        Vec3 c{0.5f, 0.5f, 0.5f};
        tris.push_back({c + d, c + e, c - d - e});
    }
    return tris;
}

std::vector<Ray> random_rays(const BBox& box, std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    BBox grown{box.lo - box.extent() * 0.5f, box.hi + box.extent() * 0.5f};
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < n; ++i) {
        Ray r;
        r.org = random_in(grown, rng);
        // Aim at the box most of the time so many rays hit.
        Vec3 target = random_in(box, rng);
        r.dir = (i % 4 == 0) ? random_unit(rng) : target - r.org;
        if (i % 7 == 0) r.tmin = 0.1f * length(box.extent());
        if (i % 11 == 0) r.tmax = 0.5f * length(box.extent());
        rays.push_back(r);
    }
    return rays;
}

std::vector<Ray> axis_parallel_rays(const BBox& box, std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    BBox grown{box.lo - box.extent() * 0.5f, box.hi + box.extent() * 0.5f};
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < n; ++i) {
        Ray r;
        const int axis = int(i % 3);
        const float sign = (i / 3) % 2 ? -1.0f : 1.0f;
        // Start outside the box on the axis (or, for some, inside it), across it elsewhere.
        Vec3 p = random_in(box, rng);
        if (i % 9 != 0) p[axis] = sign > 0 ? grown.lo[axis] : grown.hi[axis];
        // Snap some origins onto integer/half planes so rays graze quad edges and box faces.
        if (i % 5 == 0) p = {std::round(p.x * 2) / 2, std::round(p.y * 2) / 2, std::round(p.z * 2) / 2};
        Vec3 d{(i / 6) % 2 ? -0.0f : 0.0f, (i / 12) % 2 ? -0.0f : 0.0f, (i / 24) % 2 ? -0.0f : 0.0f};
        d[axis] = sign;
        r.org = p;
        r.dir = d;
        rays.push_back(r);
    }
    return rays;
}

std::vector<Ray> rays_at_edges_and_vertices(const std::vector<Triangle>& tris, const BBox& box,
                                            std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, tris.size() - 1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float radius = length(box.extent()) * 2.0f;
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < n; ++i) {
        const Triangle& t = tris[pick(rng)];
        Vec3 target;
        switch (i % 4) {
            case 0: target = t.p0; break;                       // a vertex
            case 1: target = (t.p0 + t.p1) * 0.5f; break;       // an edge midpoint
            case 2: { float s = u(rng); target = t.p1 * s + t.p2 * (1 - s); break; }  // on an edge
            default: target = t.p2; break;
        }
        // Come from the outer side of the target (within a cone about the direction from the
        // box centre), so on a convex closed mesh the ray truly enters there, not grazes.
        Vec3 outward = target - box.center();
        outward = length(outward) > 0.0f ? normalize(outward) : Vec3{0, 0, 1};
        Vec3 from = normalize(outward + random_unit(rng) * 0.5f);
        Ray r;
        r.org = target + from * radius;
        r.dir = target - r.org;
        rays.push_back(r);
    }
    return rays;
}

std::vector<Ray> camera_rays(Vec3 eye, Vec3 target, Vec3 up, float fov_deg, int width, int height) {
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

std::vector<Ray> rays_from_point(Vec3 inside, std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < n; ++i) rays.push_back({inside, 0.0f, random_unit(rng), infinity});
    return rays;
}

}  // namespace boxwood::test

namespace boxwood::test {

std::vector<Triangle> closed_cube(int n, float size) {
    // Every face evaluates its grid from the same integer formula, so vertices on cube edges
    // are bit-identical between neighbouring faces and the mesh is exactly closed.
    auto point = [&](int face, int i, int j) {
        const float a = size * float(i) / float(n), b = size * float(j) / float(n);
        switch (face) {
            case 0: return Vec3{a, b, 0};
            case 1: return Vec3{a, b, size};
            case 2: return Vec3{a, 0, b};
            case 3: return Vec3{a, size, b};
            case 4: return Vec3{0, a, b};
            default: return Vec3{size, a, b};
        }
    };
    std::vector<Triangle> tris;
    for (int f = 0; f < 6; ++f)
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                tris.push_back({point(f, i, j), point(f, i + 1, j), point(f, i + 1, j + 1)});
                tris.push_back({point(f, i, j), point(f, i + 1, j + 1), point(f, i, j + 1)});
            }
    return tris;
}

std::vector<Ray> rays_through_edges(const std::vector<Triangle>& tris, Vec3 inside, std::size_t n,
                                    std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Ray> rays;
    for (std::size_t k = 0; k < n; ++k) {
        const Triangle& t = tris[rng() % tris.size()];
        const Vec3 corners[3] = {t.p0, t.p1, t.p2};
        const Vec3 a = corners[k % 3], b = corners[(k + 1) % 3];
        const float s = (k % 7 == 0) ? 0.0f : u(rng);  // s = 0: exactly through a vertex
        rays.push_back({inside, 0.0f, (a * (1 - s) + b * s) - inside, infinity});
    }
    return rays;
}

}  // namespace boxwood::test
