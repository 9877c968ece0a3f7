#pragma once
/// \file default_scene.h
/// The built-in scene `boxwood render` draws with no SCENE: procedural, no data files.
#include "boxwood/geometry/scene.h"

namespace boxwood {

/// A closed room (white floor, ceiling and back wall, red left and green right wall) lit by
/// one emissive quad under the ceiling (facing down), holding a level-3 Menger sponge (only its
/// exposed faces), a glass sphere near the camera, a rough gold sphere and a mirror sphere:
/// about 146k triangles. Materials use MTL semantics (Kd, Ke, Ks, Ns, Ni, illum). Every mesh has
/// per-vertex normals (flat for the room and the sponge). The camera looks at the sponge.
Scene make_default_render_scene();

/// The lens the default render uses: the sponge's front face in focus, the near glass sphere
/// and the far wall visibly blurred.
struct DefaultSceneLens {
    float aperture = 0.0f;        ///< lens radius, world units
    float focus_distance = 0.0f;  ///< along the optical axis
};
DefaultSceneLens default_render_scene_lens();

}  // namespace boxwood
