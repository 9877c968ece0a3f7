#pragma once
/// \file render_setup.h
/// Scene set-up shared by `render` and `convergence` (defined in cmd_render.cpp).
#include <string>

#include "boxwood/geometry/scene.h"
#include "boxwood/render/render_scene.h"

namespace boxwood::cli {

/// The camera `render` uses for `scene` loaded from `scene_path` ("" = the built-in scene):
/// `camera_file` if given, else a cameras.json next to the scene or in its parent folder that
/// names it, else the scene's own camera, else a framing of its bounds with `fov_deg`.
/// `source` receives where it came from. Throws IoError/ParseError for a bad camera file.
Camera choose_camera(const Scene& scene, const std::string& scene_path, const std::string& camera_file, float fov_deg,
                     float aspect, std::string* source = nullptr);
// material_mapping_for() and default_environment() live in boxwood/render/render_scene.h.

}  // namespace boxwood::cli
