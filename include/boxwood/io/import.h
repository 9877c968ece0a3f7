#pragma once
/// \file import.h
/// Scene import from OBJ (+MTL), PLY (ascii, binary little/big endian) and glTF 2.0 (.gltf/.glb).
#include <cstdint>
#include <string>

#include "boxwood/geometry/scene.h"

namespace boxwood {

/// Caps that keep hostile input from exhausting memory. A file that would produce more
/// triangles than max_triangles is refused (ParseError) as soon as the count is known, before
/// the triangles are allocated: for OBJ and PLY after a scan of the file, for glTF before each
/// primitive is expanded (node instancing multiplies a small file's triangles).
struct ImportLimits {
    std::uint64_t max_triangles = default_max_triangles();
    /// 100 million triangles, or fewer on a machine with under ~30 GB of memory (about 300
    /// bytes per triangle for the scene, the BVH and the build's scratch space).
    static std::uint64_t default_max_triangles();
};

/// Loads a scene file, choosing the format from the extension (.obj, .ply, .gltf, .glb;
/// case-insensitive). Polygons are fan-triangulated (v0, vi, vi+1); primitive ids follow
/// DESIGN.md s.3. glTF node transforms are applied and the first camera, if any, is kept.
/// Throws IoError (missing/unreadable file) or ParseError (malformed content, NaN/inf
/// coordinates, indices out of range, references escaping the file's folder); the message is
/// one line "FILE[:LINE]: what is wrong".
Scene load_scene(const std::string& path, const ImportLimits& limits = {});

}  // namespace boxwood
