#pragma once
/// \file scene.h
/// A Scene: meshes, materials and an optional camera, as import produces it.
#include <optional>
#include <string>
#include <vector>

#include "boxwood/core/bbox.h"
#include "boxwood/geometry/mesh.h"
#include "boxwood/geometry/triangle.h"

namespace boxwood {

/// Surface description as read from MTL or glTF; the renderer maps it onto its own models.
struct Material {
    std::string name;
    Vec3 diffuse{0.8f, 0.8f, 0.8f};   ///< MTL Kd / glTF baseColorFactor (rgb)
    Vec3 specular{0.0f, 0.0f, 0.0f};  ///< MTL Ks
    Vec3 emission{0.0f, 0.0f, 0.0f};  ///< MTL Ke / glTF emissiveFactor: emitted radiance
    float shininess = 0.0f;           ///< MTL Ns
    float ior = 1.5f;                 ///< MTL Ni
    float dissolve = 1.0f;            ///< MTL d (1 = opaque) / glTF alpha
    int illum = 2;                    ///< MTL illum model
    float metallic = 0.0f;            ///< glTF metallicFactor
    float roughness = 1.0f;           ///< glTF roughnessFactor
    std::string diffuse_texture;      ///< path resolved inside the scene's folder, or empty
};

/// Pinhole camera in world space. fov_deg is the vertical field of view.
struct Camera {
    Vec3 eye;
    Vec3 target;
    Vec3 up{0.0f, 1.0f, 0.0f};
    float fov_deg = 40.0f;
};

/// Everything import produces. Primitive ids number the triangles of all meshes in order
/// (meshes in file order, faces in file order): see triangles().
struct Scene {
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::optional<Camera> camera;
    std::string source;  ///< file the scene came from, or a description ("built-in ...")

    std::size_t triangle_count() const {
        std::size_t n = 0;
        for (const Mesh& m : meshes) n += m.triangle_count();
        return n;
    }
    /// All triangles in primitive-id order.
    std::vector<Triangle> triangles() const {
        std::vector<Triangle> out;
        out.reserve(triangle_count());
        for (const Mesh& m : meshes)
            for (std::size_t f = 0; f < m.triangle_count(); ++f)
                out.push_back({m.position(m.indices[3 * f]), m.position(m.indices[3 * f + 1]),
                               m.position(m.indices[3 * f + 2])});
        return out;
    }
    BBox bounds() const {
        BBox b;
        for (const Mesh& m : meshes)
            for (std::size_t v = 0; v < m.vertex_count(); ++v) b.extend(m.position(std::uint32_t(v)));
        return b;
    }
};

}  // namespace boxwood
