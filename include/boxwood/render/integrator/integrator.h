#pragma once
/// \file integrator.h
/// Integrators: what one camera ray contributes to its pixel. Misses give 0 for every
/// integrator but `path`, which shows the environment (DESIGN.md s.3).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "boxwood/core/ray.h"
#include "boxwood/render/render_scene.h"
#include "boxwood/render/sampler/sampler.h"

namespace boxwood::render {

enum class IntegratorKind : std::uint8_t {
    path,     ///< unidirectional path tracing, next-event estimation + MIS (power heuristic)
    ao,       ///< ambient occlusion: cosine-weighted fraction of unoccluded directions
    normals,  ///< geometric normal of the first hit (CCW front side), components in [-1, 1]
    depth,    ///< distance from the lens point to the first hit
    heatmap,  ///< BVH nodes visited + triangles tested by the camera ray
};
std::vector<std::string> integrator_names();
IntegratorKind parse_integrator_kind(const std::string& name);  ///< InvalidArgument if unknown
std::string to_string(IntegratorKind kind);

struct IntegratorParams {
    IntegratorKind kind = IntegratorKind::path;
    int max_depth = 8;           ///< path segments: 1 = emitters seen directly, 2 = + direct light, ...
    int rr_depth = 3;            ///< Russian roulette from this segment on
    float ao_distance = 0.0f;    ///< ao ray length; 0 = 10% of the scene's bounding diagonal
};

/// Estimates the value of one camera ray. Thread-safe (const); `rays` counts the rays traced.
class Integrator {
public:
    virtual ~Integrator() = default;
    virtual Vec3 li(const Ray& ray, Sampler& sampler, std::uint64_t& rays) const = 0;
    /// False for integrators that never read the sampler (normals, depth, heatmap): the
    /// renderer then need not start it for each sample.
    virtual bool draws_samples() const { return true; }
    /// True when li_first() takes the camera ray's closest hit from the caller, so the renderer
    /// may trace camera rays in packets (Accel::intersect_packet). heatmap: false (it counts).
    virtual bool takes_first_hit() const { return false; }
    /// li(ray, ...) given `first` = scene.accel->intersect(ray), found by the caller (counted in
    /// `rays` here as li would). The same value, bit for bit.
    virtual Vec3 li_first(const Ray& ray, const Hit& first, Sampler& sampler, std::uint64_t& rays) const {
        return li(ray, sampler, rays);
    }
};

/// The integrator `params.kind` over `scene` (which must outlive it).
std::unique_ptr<Integrator> make_integrator(const RenderScene& scene, const IntegratorParams& params);

/// Geometric helpers shared by the integrators (public for the tests).
/// Unit geometric normal of a triangle, on its counter-clockwise (front) side.
Vec3 face_normal(const Triangle& t);
/// Cosine-weighted direction around +z for a 2-D sample.
Vec3 cosine_hemisphere(Vec2f u);

}  // namespace boxwood::render
