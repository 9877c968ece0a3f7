#include "boxwood/render/render_scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace boxwood::render {

MaterialMapping material_mapping_for(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return (ext == ".gltf" || ext == ".glb") ? MaterialMapping::gltf : MaterialMapping::mtl;
}

Vec3 default_environment(const Scene& scene) {
    for (const Material& m : scene.materials)
        if (m.emission.x > 0 || m.emission.y > 0 || m.emission.z > 0) return {0, 0, 0};
    return {1, 1, 1};
}

RenderScene RenderScene::build(const Scene& scene, const BuildOptions& options, MaterialMapping mapping,
                               Vec3 environment) {
    RenderScene rs;
    rs.triangles = scene.triangles();
    rs.environment = environment;
    for (const Material& m : scene.materials)
        rs.materials.push_back(mapping == MaterialMapping::gltf ? map_gltf_material(m) : map_mtl_material(m));
    const auto default_material = std::uint32_t(rs.materials.size());
    rs.materials.push_back(RenderMaterial{});

    // Per-prim material and (if every mesh has them) shading normals.
    bool all_normals = !scene.meshes.empty();
    for (const Mesh& mesh : scene.meshes) all_normals = all_normals && !mesh.normals.empty();
    rs.material_of_prim.reserve(rs.triangles.size());
    if (all_normals) rs.normals.reserve(rs.triangles.size());
    for (const Mesh& mesh : scene.meshes) {
        for (std::size_t f = 0; f < mesh.triangle_count(); ++f) {
            std::int32_t id = mesh.material_ids.empty() ? -1 : mesh.material_ids[f];
            rs.material_of_prim.push_back(id >= 0 && std::size_t(id) < scene.materials.size() ? std::uint32_t(id)
                                                                                              : default_material);
            if (all_normals) {
                std::array<Vec3, 3> n;
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t v = mesh.indices[3 * f + std::size_t(k)];
                    n[std::size_t(k)] = {mesh.normals[3 * v], mesh.normals[3 * v + 1], mesh.normals[3 * v + 2]};
                }
                rs.normals.push_back(n);
            }
        }
    }

    rs.bounds = scene.bounds();
    rs.diagonal = rs.bounds.is_empty() ? 1.0f : std::max(length(rs.bounds.extent()), 1e-20f);
    rs.epsilon = rs.diagonal * 1e-5f;

    // Emitters, weighted by area x luminance.
    rs.emitter_index.assign(rs.triangles.size(), -1);
    double total = 0.0;
    std::vector<double> weights;
    for (std::size_t prim = 0; prim < rs.triangles.size(); ++prim) {
        const RenderMaterial& m = rs.material(std::uint32_t(prim));
        const Triangle& t = rs.triangles[prim];
        if (!m.is_emissive() || is_degenerate(t)) continue;
        const double area = 0.5 * double(length(cross(t.p1 - t.p0, t.p2 - t.p0)));
        const double w = area * (0.2126 * m.emission.x + 0.7152 * m.emission.y + 0.0722 * m.emission.z);
        if (!(w > 0.0)) continue;
        rs.emitter_index[prim] = std::int32_t(rs.emitters.size());
        rs.emitters.push_back(std::uint32_t(prim));
        weights.push_back(w);
        total += w;
    }
    double running = 0.0;
    for (double w : weights) {
        running += w;
        rs.emitter_cdf.push_back(float(running / total));
    }
    if (!rs.emitter_cdf.empty()) rs.emitter_cdf.back() = 1.0f;

    rs.accel = build_accel(rs.triangles, options);
    return rs;
}

}  // namespace boxwood::render
