#pragma once
/// \file camera_list.h
/// Camera lists in the cameras.json format of ../shared/scenes: a JSON object whose entries
/// name a scene `file` (relative to the list) with `eye`, `target`, optional `up` (default
/// 0,1,0) and optional `fov_deg` (vertical, default 40).
#include <optional>
#include <string>

#include "boxwood/geometry/scene.h"

namespace boxwood {

struct ListedCamera {
    Camera camera;
    std::string list;  ///< the cameras.json it came from
    std::string key;   ///< its entry's key
};

/// The camera for `scene_path` from `cameras_file` or, when that is empty, from cameras.json
/// in the scene's folder, then in its parent folder (the first list naming the scene wins).
/// Returns nullopt if no list names the scene. Throws IoError if `cameras_file` is given but
/// cannot be read, and ParseError ("LIST: entry 'KEY': what") if a list that is read is not
/// valid JSON, is not an object, or the scene's entry has a value that is not finite, a fov
/// outside (0, 180), eye equal to target, or a zero up vector.
std::optional<ListedCamera> find_listed_camera(const std::string& scene_path, const std::string& cameras_file = "");

}  // namespace boxwood
