#include "checking.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace boxwood::bench {

namespace {

constexpr float t_tolerance = 1e-5f;     // the test suites' relative t tolerance
constexpr float edge_tolerance = 1e-4f;  // barycentric distance to an edge
constexpr float end_tolerance = 1e-4f;   // relative distance of t to tmin / tmax

/// True when `hit` lies so close to an edge or an end of the ray's interval that another
/// (non-watertight, differently rounded) triangle test may legitimately decide it otherwise.
bool borderline(const Hit& hit, const Ray& ray) {
    if (!hit.is_hit()) return false;
    const float w = 1.0f - hit.u - hit.v;
    if (std::min({hit.u, hit.v, w}) < edge_tolerance) return true;
    if (std::fabs(hit.t - ray.tmin) <= end_tolerance * std::max(std::fabs(ray.tmin), std::fabs(hit.t))) return true;
    return std::isfinite(ray.tmax) && std::fabs(ray.tmax - hit.t) <= end_tolerance * std::fabs(ray.tmax);
}

}  // namespace

bool hits_agree(const Hit& a, const Hit& b) {
    if (a.prim == b.prim) return true;
    return a.is_hit() && b.is_hit() && std::fabs(a.t - b.t) <= t_tolerance * std::max(std::fabs(a.t), std::fabs(b.t));
}

Reference make_reference(const BruteForce& brute, const Workload& workload, std::size_t max_rays) {
    Reference ref;
    ref.indices = spaced_indices(workload.rays.size(), max_rays);
    ref.hits.resize(ref.indices.size());
    if (workload.any_hit) ref.occluded.resize(ref.indices.size());
    tbb::parallel_for(std::size_t(0), ref.indices.size(), [&](std::size_t k) {
        const Ray& ray = workload.rays[ref.indices[k]];
        ref.hits[k] = brute.intersect(ray);
        if (workload.any_hit) ref.occluded[k] = brute.occluded(ray) ? 1 : 0;
    });
    return ref;
}

CheckResult check_against(const System& system, const Workload& workload, const Reference& ref,
                          const BruteForce* own_test) {
    CheckResult result;
    for (std::size_t k = 0; k < ref.indices.size(); ++k) {
        const Ray& ray = workload.rays[ref.indices[k]];
        result.rays++;
        if (workload.any_hit) {
            const bool got = system.occluded_one(ray);
            if (got == bool(ref.occluded[k])) {
                result.agree++;
                continue;
            }
            // Missed occluder: the reference's own closest hit must be borderline. Extra
            // occluder: the system's closest hit must be.
            const Hit witness = got ? system.intersect_one(ray) : ref.hits[k];
            const bool explained = borderline(witness, ray) || (own_test && own_test->occluded(ray) == got);
            (explained ? result.tolerated : result.wrong)++;
        } else {
            const Hit got = system.intersect_one(ray);
            if (hits_agree(got, ref.hits[k])) {
                result.agree++;
                continue;
            }
            const bool explained = borderline(got, ray) || borderline(ref.hits[k], ray) ||
                                   (own_test && hits_agree(got, own_test->intersect(ray)));
            (explained ? result.tolerated : result.wrong)++;
        }
    }
    return result;
}

}  // namespace boxwood::bench
