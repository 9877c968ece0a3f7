#pragma once
/// \file import.h
/// Scene import from OBJ (+MTL), PLY (ascii, binary little/big endian) and glTF 2.0 (.gltf/.glb).
#include <string>

#include "boxwood/geometry/scene.h"

namespace boxwood {

/// Loads a scene file, choosing the format from the extension (.obj, .ply, .gltf, .glb;
/// case-insensitive). Polygons are fan-triangulated (v0, vi, vi+1); primitive ids follow
/// DESIGN.md s.3. glTF node transforms are applied and the first camera, if any, is kept.
/// Throws IoError (missing/unreadable file) or ParseError (malformed content, NaN/inf
/// coordinates, indices out of range, references escaping the file's folder); the message is
/// one line "FILE[:LINE]: what is wrong".
Scene load_scene(const std::string& path);

}  // namespace boxwood
