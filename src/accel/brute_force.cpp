#include "boxwood/accel/brute_force.h"

#include <chrono>

namespace boxwood {

BruteForce::BruteForce(std::span<const Triangle> triangles, TriangleTest test) : test_(test) {
    auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        if (is_degenerate(triangles[i])) continue;
        triangles_.push_back(triangles[i]);
        prim_ids_.push_back(std::uint32_t(i));
    }
    stats_.accel = "brute";
    stats_.triangles = triangles.size();
    stats_.degenerate = triangles.size() - triangles_.size();
    // One leaf holding everything: SAH cost = number of triangles (DESIGN.md s.3).
    stats_.nodes = 1;
    stats_.leaves = 1;
    stats_.sah_cost = double(triangles_.size());
    stats_.bytes = triangles_.size() * (sizeof(Triangle) + sizeof(std::uint32_t));
    stats_.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

template <TriangleTest Test>
Hit BruteForce::intersect_impl(const Ray& ray) const {
    Hit best;
    if (!is_valid_ray(ray)) return best;
    const TriangleTester<Test> tester(ray);
    float tmax = ray.tmax;
    for (std::size_t i = 0; i < triangles_.size(); ++i) {
        TriangleHit h;
        // Strict improvement keeps the lowest primitive id on exact ties.
        if (tester(ray, triangles_[i], tmax, h) && (h.t < best.t)) {
            best = {h.t, prim_ids_[i], h.u, h.v};
            tmax = h.t;
        }
    }
    return best;
}

template <TriangleTest Test>
bool BruteForce::occluded_impl(const Ray& ray) const {
    if (!is_valid_ray(ray)) return false;
    const TriangleTester<Test> tester(ray);
    for (const Triangle& tri : triangles_) {
        TriangleHit h;
        if (tester(ray, tri, ray.tmax, h)) return true;
    }
    return false;
}

Hit BruteForce::intersect(const Ray& ray) const {
    return test_ == TriangleTest::watertight ? intersect_impl<TriangleTest::watertight>(ray)
                                             : intersect_impl<TriangleTest::moller_trumbore>(ray);
}

bool BruteForce::occluded(const Ray& ray) const {
    return test_ == TriangleTest::watertight ? occluded_impl<TriangleTest::watertight>(ray)
                                             : occluded_impl<TriangleTest::moller_trumbore>(ray);
}

Hit BruteForce::intersect_counted(const Ray& ray, TraversalCounters& counters) const {
    counters.nodes_visited += 1;
    counters.triangles_tested += triangles_.size();
    return intersect(ray);
}

}  // namespace boxwood
