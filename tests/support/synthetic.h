#pragma once
/// Synthetic triangle sets and ray sets for the property tests, all seeded.
#include <cstdint>
#include <vector>

#include "boxwood/core/ray.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood::test {

/// n random triangles in the unit cube, sizes from tiny to a third of the cube.
std::vector<Triangle> random_soup(std::size_t n, std::uint32_t seed);
/// A grid of axis-aligned unit quads (2 triangles each) in planes x = i, y = j, z = k.
std::vector<Triangle> axis_aligned_quads(int per_axis);
/// A closed, watertight subdivided icosahedron (sphere) of the given radius and depth.
std::vector<Triangle> closed_sphere(Vec3 center, float radius, int subdivisions);
/// Zero-area (repeated vertex, collinear), sliver and huge triangles mixed with normal ones.
std::vector<Triangle> hostile_triangles(std::uint32_t seed);

/// Random rays: origins in the box grown by half its size, directions uniform on the sphere.
std::vector<Ray> random_rays(const BBox& box, std::size_t n, std::uint32_t seed);
/// Axis-parallel rays (both signs, including -0.0 and +0.0 for the other components).
std::vector<Ray> axis_parallel_rays(const BBox& box, std::size_t n, std::uint32_t seed);
/// Rays from outside points aimed exactly at vertices and edge points of triangles, arriving
/// from the side facing away from the box centre.
std::vector<Ray> rays_at_edges_and_vertices(const std::vector<Triangle>& tris, const BBox& box,
                                            std::size_t n, std::uint32_t seed);
/// Primary rays of a pinhole camera (vertical fov in degrees) through pixel centres, row 0 at
/// the top, row-major; unit directions.
std::vector<Ray> camera_rays(Vec3 eye, Vec3 target, Vec3 up, float fov_deg, int width, int height);
/// Rays starting at `inside` in random directions.
std::vector<Ray> rays_from_point(Vec3 inside, std::size_t n, std::uint32_t seed);

BBox bounds_of(const std::vector<Triangle>& tris);

}  // namespace boxwood::test

namespace boxwood::test {
/// A closed cube [0, size]^3 whose faces are n x n grids of quads split along a diagonal.
std::vector<Triangle> closed_cube(int n, float size);
/// Rays from `inside` through points on the edges of random triangles of `tris` (each ray
/// leaves a closed mesh exactly through a shared edge or vertex).
std::vector<Ray> rays_through_edges(const std::vector<Triangle>& tris, Vec3 inside, std::size_t n,
                                    std::uint32_t seed);
}  // namespace boxwood::test
