#pragma once
/// \file procedural.h
/// Built-in procedural meshes: scenes that need no data files.
#include "boxwood/geometry/scene.h"

namespace boxwood {

/// A closed UV sphere of radius r at center c: `rings` bands of `segments` quads (2 triangles
/// each), except the two polar bands, which are fans around one shared pole vertex, so
/// 2 * segments * (rings - 1) triangles and none of zero area.
Mesh make_uv_sphere(Vec3 center, float radius, int rings, int segments);

/// The small built-in scene used by `stats` with no file: a few spheres on a ground plane,
/// about 20k triangles, with a camera.
Scene make_builtin_scene();

}  // namespace boxwood
