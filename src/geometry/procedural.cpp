#include "boxwood/geometry/procedural.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace boxwood {

namespace {

void push_vertex(Mesh& mesh, Vec3 p, Vec3 n) {
    mesh.positions.insert(mesh.positions.end(), {p.x, p.y, p.z});
    mesh.normals.insert(mesh.normals.end(), {n.x, n.y, n.z});
}

void push_triangle(Mesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    mesh.indices.insert(mesh.indices.end(), {a, b, c});
}

/// A flat grid of `cells` x `cells` quads on y = height covering [-half, half]^2 in x and z,
/// facing +y (counter-clockwise seen from above).
Mesh make_ground_grid(float half, float height, int cells) {
    Mesh mesh;
    mesh.name = "ground";
    const int n = cells + 1;
    for (int iz = 0; iz < n; ++iz)
        for (int ix = 0; ix < n; ++ix) {
            const float x = -half + 2.0f * half * float(ix) / float(cells);
            const float z = -half + 2.0f * half * float(iz) / float(cells);
            push_vertex(mesh, {x, height, z}, {0.0f, 1.0f, 0.0f});
        }
    auto at = [n](int ix, int iz) { return std::uint32_t(iz * n + ix); };
    for (int iz = 0; iz < cells; ++iz)
        for (int ix = 0; ix < cells; ++ix) {
            // (x, z) -> (x, z+1) -> (x+1, z) turns counter-clockwise about +y.
            push_triangle(mesh, at(ix, iz), at(ix, iz + 1), at(ix + 1, iz));
            push_triangle(mesh, at(ix + 1, iz), at(ix, iz + 1), at(ix + 1, iz + 1));
        }
    return mesh;
}

}  // namespace

Mesh make_uv_sphere(Vec3 center, float radius, int rings, int segments) {
    rings = std::max(rings, 2);
    segments = std::max(segments, 3);
    Mesh mesh;
    mesh.name = "sphere";
    // One shared vertex per pole and no duplicated seam column, so the mesh is closed
    // (watertight tests can aim at its edges and vertices). The pole rows are triangle fans:
    // splitting them into two triangles per quad would make one of each pair zero-area.
    const auto point = [&](int ring, int segment) {
        const float theta = std::numbers::pi_v<float> * float(ring) / float(rings);
        const float phi = 2.0f * std::numbers::pi_v<float> * float(segment) / float(segments);
        return Vec3{std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
    };
    push_vertex(mesh, center + Vec3{0.0f, radius, 0.0f}, {0.0f, 1.0f, 0.0f});  // north pole = 0
    for (int ring = 1; ring < rings; ++ring)
        for (int segment = 0; segment < segments; ++segment) {
            const Vec3 n = point(ring, segment);
            push_vertex(mesh, center + n * radius, n);
        }
    const auto south = std::uint32_t(mesh.vertex_count());
    push_vertex(mesh, center - Vec3{0.0f, radius, 0.0f}, {0.0f, -1.0f, 0.0f});

    // Vertex of (ring, segment) for 1 <= ring < rings; segments wrap around.
    const auto at = [&](int ring, int segment) {
        return std::uint32_t(1 + (ring - 1) * segments + segment % segments);
    };
    // Winding: counter-clockwise seen from outside (outward geometric normal).
    for (int s = 0; s < segments; ++s) push_triangle(mesh, 0, at(1, s + 1), at(1, s));
    for (int ring = 1; ring + 1 < rings; ++ring)
        for (int s = 0; s < segments; ++s) {
            push_triangle(mesh, at(ring, s), at(ring, s + 1), at(ring + 1, s));
            push_triangle(mesh, at(ring + 1, s), at(ring, s + 1), at(ring + 1, s + 1));
        }
    for (int s = 0; s < segments; ++s) push_triangle(mesh, south, at(rings - 1, s), at(rings - 1, s + 1));
    return mesh;
}

Scene make_builtin_scene() {
    Scene scene;
    scene.source = "built-in scene";

    const auto add_material = [&](const char* name, Vec3 diffuse) {
        Material m;
        m.name = name;
        m.diffuse = diffuse;
        scene.materials.push_back(m);
        return std::int32_t(scene.materials.size() - 1);
    };
    const auto add_mesh = [&](Mesh mesh, const char* name, std::int32_t material) {
        mesh.name = name;
        mesh.material_ids.assign(mesh.triangle_count(), material);
        scene.meshes.push_back(std::move(mesh));
    };

    // Ground: 40x40 quads (3,200 triangles); spheres of three sizes resting on it.
    // Total: 3,200 + 9,024 + 3,968 + 2,208 + 1,472 = 19,872 triangles.
    add_mesh(make_ground_grid(4.0f, 0.0f, 40), "ground", add_material("ground", {0.7f, 0.7f, 0.7f}));
    add_mesh(make_uv_sphere({0.0f, 1.0f, 0.0f}, 1.0f, 48, 96), "sphere_large",
             add_material("red", {0.75f, 0.2f, 0.15f}));
    add_mesh(make_uv_sphere({-1.9f, 0.6f, 0.7f}, 0.6f, 32, 64), "sphere_medium",
             add_material("green", {0.2f, 0.6f, 0.25f}));
    add_mesh(make_uv_sphere({1.55f, 0.4f, 1.0f}, 0.4f, 24, 48), "sphere_small",
             add_material("blue", {0.2f, 0.3f, 0.75f}));
    add_mesh(make_uv_sphere({1.2f, 0.25f, -1.3f}, 0.25f, 24, 32), "sphere_tiny",
             add_material("white", {0.9f, 0.9f, 0.9f}));

    Camera camera;
    camera.eye = {0.0f, 2.0f, 6.5f};
    camera.target = {0.0f, 0.7f, 0.0f};
    camera.up = {0.0f, 1.0f, 0.0f};
    camera.fov_deg = 40.0f;
    scene.camera = camera;
    return scene;
}

}  // namespace boxwood
