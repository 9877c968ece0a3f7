#pragma once
/// \file render_scene.h
/// What the integrators read: the accelerator, the triangles and their render materials,
/// shading normals, and the lights (emissive triangles and the environment).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/geometry/scene.h"
#include "boxwood/render/integrator/material.h"

namespace boxwood::render {

/// Which material mapping to use for a Scene.
enum class MaterialMapping : std::uint8_t { mtl, gltf };

/// The mapping for a scene file: gltf for .gltf/.glb (case-insensitive), else mtl.
MaterialMapping material_mapping_for(const std::string& path);

/// The default constant environment: black when any material emits, else white (1,1,1).
Vec3 default_environment(const Scene& scene);

/// A scene prepared for rendering. Geometry is reached only through `accel`.
struct RenderScene {
    std::vector<Triangle> triangles;              ///< by primitive id
    std::vector<std::array<Vec3, 3>> normals;     ///< per-vertex shading normals by prim, or empty
    std::vector<std::uint32_t> material_of_prim;  ///< index into materials
    std::vector<RenderMaterial> materials;        ///< the last entry is the default material
    std::unique_ptr<Accel> accel;
    BBox bounds;
    float diagonal = 1.0f;  ///< length of the bounds' diagonal (>= tiny)
    float epsilon = 1e-5f;  ///< ray offset scale: diagonal * 1e-5

    // Lights: emissive triangles picked in proportion to area x luminance of their emission.
    std::vector<std::uint32_t> emitters;      ///< prim ids
    std::vector<float> emitter_cdf;           ///< inclusive CDF over emitters, last = 1
    std::vector<std::int32_t> emitter_index;  ///< per prim: index into emitters, or -1
    Vec3 environment{0.0f, 0.0f, 0.0f};       ///< constant environment radiance

    /// Builds the accelerator over `scene` and gathers materials and lights.
    static RenderScene build(const Scene& scene, const BuildOptions& options, MaterialMapping mapping,
                             Vec3 environment);

    const RenderMaterial& material(std::uint32_t prim) const { return materials[material_of_prim[prim]]; }
    /// Probability of choosing emitter `i` (index into emitters).
    float emitter_probability(std::size_t i) const {
        return emitter_cdf[i] - (i ? emitter_cdf[i - 1] : 0.0f);
    }
};

}  // namespace boxwood::render
