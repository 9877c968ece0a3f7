#include "boxwood/render/integrator/material.h"

#include <algorithm>
#include <cmath>

namespace boxwood::render {

namespace {
float max_component(Vec3 v) { return std::max(v.x, std::max(v.y, v.z)); }
}  // namespace

std::string to_string(BsdfKind kind) {
    switch (kind) {
    case BsdfKind::diffuse: return "diffuse";
    case BsdfKind::mirror: return "mirror";
    case BsdfKind::dielectric: return "dielectric";
    case BsdfKind::conductor: return "conductor";
    case BsdfKind::plastic: return "plastic";
    }
    return "?";
}

RenderMaterial map_mtl_material(const Material& m) {
    RenderMaterial out;
    out.albedo = m.diffuse;
    out.emission = m.emission;
    out.ior = m.ior > 1.0f ? m.ior : 1.5f;
    const bool has_specular = max_component(m.specular) > 0.0f;
    const bool has_diffuse = max_component(m.diffuse) > 0.0f;
    // Phong exponent -> GGX alpha (Walter et al. 2007: alpha_p = 2 / alpha_b^2 - 2).
    const float alpha = std::sqrt(2.0f / (std::max(m.shininess, 0.0f) + 2.0f));
    if (m.illum == 4 || m.illum == 6 || m.illum == 7 || m.dissolve < 1.0f) {
        out.kind = BsdfKind::dielectric;
    } else if (m.illum == 3 || m.illum == 5 || (has_specular && !has_diffuse)) {
        out.specular = has_specular ? m.specular : Vec3{1, 1, 1};
        out.kind = m.shininess >= 1000.0f ? BsdfKind::mirror : BsdfKind::conductor;
        out.alpha = alpha;
    } else if (has_specular && m.illum != 0 && m.illum != 1) {
        out.kind = BsdfKind::plastic;
        out.alpha = std::max(alpha, 0.02f);
    } else {
        out.kind = BsdfKind::diffuse;
    }
    return out;
}

RenderMaterial map_gltf_material(const Material& m) {
    RenderMaterial out;
    out.albedo = m.diffuse;
    out.emission = m.emission;
    out.ior = 1.5f;
    const float alpha = std::clamp(m.roughness, 0.0f, 1.0f) * std::clamp(m.roughness, 0.0f, 1.0f);
    if (m.metallic >= 0.5f) {
        out.specular = m.diffuse;
        out.kind = alpha < 0.001f ? BsdfKind::mirror : BsdfKind::conductor;
        out.alpha = alpha;
    } else if (m.roughness < 1.0f) {
        out.kind = BsdfKind::plastic;
        out.alpha = std::max(alpha, 0.02f);
    } else {
        out.kind = BsdfKind::diffuse;
    }
    return out;
}

}  // namespace boxwood::render
