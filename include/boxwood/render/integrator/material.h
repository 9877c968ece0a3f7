#pragma once
/// \file material.h
/// The renderer's own surface models and the mapping from imported (MTL / glTF) materials.
#include <cstdint>
#include <string>

#include "boxwood/core/vec3.h"
#include "boxwood/geometry/scene.h"

namespace boxwood::render {

/// Surface models the path tracer knows.
enum class BsdfKind : std::uint8_t {
    diffuse,     ///< Lambertian, albedo `albedo`; reflects on both sides
    mirror,      ///< perfect specular reflection tinted by `specular`
    dielectric,  ///< smooth glass: Fresnel reflection + refraction with index `ior`
    conductor,   ///< rough metal: GGX microfacets, roughness `alpha`, Schlick Fresnel with F0 = `specular`
    plastic,     ///< GGX dielectric coat (index `ior`, roughness `alpha`) over a diffuse base `albedo`
};
std::string to_string(BsdfKind kind);

/// One material as the renderer uses it. `emission` is the radiance leaving the front face.
struct RenderMaterial {
    BsdfKind kind = BsdfKind::diffuse;
    Vec3 albedo{0.8f, 0.8f, 0.8f};
    Vec3 specular{1.0f, 1.0f, 1.0f};
    float alpha = 0.0f;  ///< GGX alpha (= perceptual roughness squared)
    float ior = 1.5f;
    Vec3 emission{0.0f, 0.0f, 0.0f};

    bool is_emissive() const { return emission.x > 0.0f || emission.y > 0.0f || emission.z > 0.0f; }
};

/// MTL: Ke -> emission; illum 4/6/7 or d < 1 -> dielectric (Ni); illum 3/5 or (Ks > 0, Kd = 0)
/// -> mirror when Ns >= 1000, else conductor with F0 = Ks and alpha = sqrt(2 / (Ns + 2));
/// Ks > 0 with Kd > 0 -> plastic (Kd base, same alpha, Ni); otherwise diffuse Kd.
/// docs/rendering.md has the table.
RenderMaterial map_mtl_material(const Material& material);
/// glTF metallic-roughness: metallic >= 0.5 -> conductor with F0 = baseColor and alpha =
/// roughness^2 (mirror when alpha < 0.001); alpha < 1 with roughness < 1 -> plastic; dissolve < 1
/// is ignored (alpha blending is not glass); otherwise diffuse baseColor. emissiveFactor -> emission.
RenderMaterial map_gltf_material(const Material& material);

}  // namespace boxwood::render
