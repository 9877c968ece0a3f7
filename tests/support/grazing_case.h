#pragma once
/// \file grazing_case.h
/// The glTF diorama's triangle 97810 and one of its reversed shadow rays, which grazes it (cosine
/// 2.8e-4 between the triangle's normal and the ray) and ends at the surface it left.
/// Moller-Trumbore hits it at t 6.25962, before tmax 6.26175 (3.4e-4 relative from it, beyond the
/// bench's end tolerance); the watertight test at 6.26300 (the exact t), after tmax; both hits lie
/// 0.01 or more from every edge. The bench's check tests (test_bench_check, test_cli_bench) use it.
#include "boxwood/core/ray.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood::test {

inline const Triangle grazed_triangle{{-0.223043188f, -0.165762246f, 0.4201051f},
                                      {-0.391705036f, -0.195424482f, 0.701206446f},
                                      {-0.383200794f, -0.307601362f, 0.701151013f}};
inline const Ray grazing_ray{{-0.149317622f, 6.02111149f, -0.466191888f}, 0.0f,
                             {-0.0159298331f, -0.988788605f, 0.148469865f}, 6.26174593f};

}  // namespace boxwood::test
