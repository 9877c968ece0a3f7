#pragma once
/// \file workloads.h
/// The benchmark's ray sets, identical for every system: primary rays through pixel centres,
/// one cosine-weighted diffuse bounce and one shadow ray per primary hit, or a ray file.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/geometry/scene.h"

namespace boxwood::bench {

/// One named ray set. any_hit workloads are timed with occluded(), the others with intersect().
struct Workload {
    std::string name;  ///< primary | diffuse | shadow | file
    bool any_hit = false;
    std::vector<Ray> rays;
    /// primary only: the image size, so packet systems can trace 4x4 pixel tiles.
    int width = 0, height = 0;
};

/// Where a camera came from, for the report.
struct ResolvedCamera {
    Camera camera;
    std::string source;  ///< "command line" | "cameras.json (KEY)" | "glTF" | "framing of the bounds"
};

/// A camera framing `bounds`: looking at the centre from +z (slightly above), 40 degree fov,
/// far enough back that the bounding sphere fits the vertical field of view.
Camera framing_camera(const BBox& bounds);

/// One ray per pixel centre, row-major, row 0 at the top; unit directions, tmin 0, tmax inf.
std::vector<Ray> make_primary_rays(const Camera& camera, int width, int height);

/// Per primary hit (in ray order): a cosine-weighted direction about the geometric normal
/// flipped to face the incoming ray, from the hit point, tmin = `tmin`, tmax = inf. The random
/// numbers come from (seed, ray index), so the set does not depend on the thread count.
std::vector<Ray> make_diffuse_rays(std::span<const Triangle> triangles, std::span<const Ray> primary,
                                   std::span<const Hit> hits, float tmin, std::uint64_t seed);

/// Per primary hit: a unit-direction ray from the hit point towards `light`, tmin = `tmin`,
/// tmax = the distance to the light (any hit).
std::vector<Ray> make_shadow_rays(std::span<const Ray> primary, std::span<const Hit> hits, Vec3 light,
                                  float tmin);

/// The default light: above the centre of the bounds, half a diagonal over the top (+y).
Vec3 default_light(const BBox& bounds);

/// `n` random triangles in the unit cube, each about the size a uniform tessellation of the cube
/// into n triangles would give (edge ~ 2 / cbrt(n)); deterministic for (n, seed).
std::vector<Triangle> make_synthetic_triangles(std::uint64_t n, std::uint64_t seed);

/// Up to `max_count` evenly spaced indices into [0, n) (all of them when n <= max_count).
std::vector<std::uint32_t> spaced_indices(std::size_t n, std::size_t max_count);

/// A packet lane with no ray (the image's edge, or the padding of the last packet).
inline constexpr std::uint32_t no_ray = 0xFFFFFFFFu;

/// Ray indices of `w` grouped into packets of `lanes` (8 or 16), `lanes` per packet: tiles of
/// 4 x lanes/4 pixels of a primary image, else consecutive rays; missing lanes are no_ray. The
/// boxwood and Embree packet rows share it, so both trace the same packets.
std::vector<std::uint32_t> packet_groups(const Workload& w, int lanes);

}  // namespace boxwood::bench
