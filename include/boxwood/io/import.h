#pragma once
/// \file import.h
/// Scene import from OBJ (+MTL), PLY (ascii, binary little/big endian) and glTF 2.0 (.gltf/.glb).
#include <cstdint>
#include <string>

#include "boxwood/geometry/scene.h"

namespace boxwood {

/// Caps that keep hostile input from exhausting memory. A file that would produce more
/// triangles than max_triangles, or more than max_memory / bytes_per_triangle, is refused
/// (ParseError) as soon as the count is known, before the triangles are allocated: for OBJ and
/// PLY after a scan of the file, for glTF before each primitive is expanded (node instancing
/// multiplies a small file's triangles).
struct ImportLimits {
    /// Memory a triangle takes at the peak of loading and building: the default build peaks at
    /// 202 bytes per triangle above the mesh (bench/build_memory.cpp, docs/performance.md), and
    /// the mesh and the loader's copy of it take the rest.
    static constexpr std::uint64_t bytes_per_triangle = 300;
    static constexpr std::uint64_t default_max_triangles = 100'000'000;
    /// This machine's physical memory in bytes (64 GiB when the system does not say).
    static std::uint64_t physical_memory();

    std::uint64_t max_triangles = default_max_triangles;
    std::uint64_t max_memory = physical_memory();  ///< bytes (the CLI's --max-memory)
};

/// Loads a scene file, choosing the format from the extension (.obj, .ply, .gltf, .glb;
/// case-insensitive). Polygons are fan-triangulated (v0, vi, vi+1); primitive ids follow
/// DESIGN.md s.3. glTF node transforms are applied and the first camera, if any, is kept.
/// Throws IoError (missing/unreadable file) or ParseError (malformed content, NaN/inf
/// coordinates, indices out of range, references escaping the file's folder); the message is
/// one line "FILE[:LINE]: what is wrong".
Scene load_scene(const std::string& path, const ImportLimits& limits = {});

}  // namespace boxwood
