#pragma once
/// \file procedural.h
/// Built-in procedural meshes: scenes that need no data files.
#include "boxwood/geometry/scene.h"

namespace boxwood {

/// A UV sphere of radius r at center c with `rings` x `segments` quads (2 triangles each).
Mesh make_uv_sphere(Vec3 center, float radius, int rings, int segments);

/// The small built-in scene used by `stats` with no file: a few spheres on a ground plane,
/// about 20k triangles, with a camera.
Scene make_builtin_scene();

}  // namespace boxwood
