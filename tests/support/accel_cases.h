#pragma once
/// The scene cases every accelerator is checked on against brute force (real scans and hostile
/// synthetic scenes), and the ray-by-ray exact comparison itself.
#include <cstdint>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "test_support.h"  // sanitized_build

namespace boxwood::test {

/// A scene case: triangles plus the rays to check.
struct AccelCase {
    std::string name;
    std::vector<Triangle> triangles;
    std::vector<Ray> rays;
    bool all_must_hit = false;  ///< closed mesh: edge/vertex rays and rays from inside
    /// Rays that start on a box face and leave it at a tiny angle: Moller-Trumbore, which is not
    /// watertight, can accept a hit a fraction of an ulp outside the triangle (and its box)
    /// there, which brute force reports and a culling structure cannot see. Watertight only.
    bool watertight_only = false;
    /// A real scan (tens of thousands of triangles): the costly case to build and to brute-force.
    bool real_scan = false;
};

/// Every case, built once: the bunny, random soups, axis-aligned quads hit by axis-parallel
/// rays, closed meshes hit through edges and vertices, hostile and degenerate triangles, one
/// triangle, an empty scene, invalid rays, and the hard cases for space subdivision (triangles
/// straddling many cells, triangles lying on split planes, rays ending inside a cell before the
/// hit, a teapot in a stadium, triangles sorted along one axis).
const std::vector<AccelCase>& accel_cases();

/// Checks `accel` (built over accel_cases()[case_index].triangles with `test`) against brute
/// force ray by ray: closest hit bit-identical (t, prim, u, v), counted hit equal, any hit with
/// the full range and with tmax just short of the closest hit. Reports with gtest assertions.
void check_against_brute(const Accel& accel, std::size_t case_index, TriangleTest test);

/// Checks accel.intersect_packet / occluded_packet against brute force on the case's rays in
/// packets of `packet_size` (1..16) lanes: consecutive rays (coherent where the case's rays
/// are) and strided ones (mixed signs and origins), each with every lane active and with a
/// partial mask. Active lanes must equal brute force bit for bit (closest hit; any hit with the
/// full range and with tmax just short of the closest hit), inactive lanes must be untouched.
void check_packets_against_brute(const Accel& accel, std::size_t case_index, TriangleTest test, int packet_size);

}  // namespace boxwood::test
