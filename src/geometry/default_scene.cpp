#include "boxwood/geometry/default_scene.h"

#include <array>
#include <vector>

#include "boxwood/geometry/procedural.h"

namespace boxwood {

namespace {

/// Appends quad (a, b, c, d) as triangles (a, b, c), (a, c, d); its front side is the one from
/// which a, b, c run counter-clockwise (normal cross(b - a, c - a)). Flat per-vertex normals.
void add_quad(Mesh& mesh, Vec3 a, Vec3 b, Vec3 c, Vec3 d, std::int32_t material) {
    const Vec3 n = normalize(cross(b - a, c - a));
    const auto base = std::uint32_t(mesh.vertex_count());
    for (Vec3 p : {a, b, c, d}) {
        mesh.positions.insert(mesh.positions.end(), {p.x, p.y, p.z});
        mesh.normals.insert(mesh.normals.end(), {n.x, n.y, n.z});
    }
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    mesh.material_ids.insert(mesh.material_ids.end(), {material, material});
}

/// A box [lo, hi] seen from inside: every face's front side points into the box.
void add_room(Mesh& mesh, Vec3 lo, Vec3 hi, std::int32_t white, std::int32_t red, std::int32_t green) {
    const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    add_quad(mesh, {x0, y0, z0}, {x0, y0, z1}, {x1, y0, z1}, {x1, y0, z0}, white);  // floor, +y
    add_quad(mesh, {x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}, white);  // ceiling, -y
    add_quad(mesh, {x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0}, white);  // back, +z
    add_quad(mesh, {x0, y0, z1}, {x0, y1, z1}, {x1, y1, z1}, {x1, y0, z1}, white);  // front, -z
    add_quad(mesh, {x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}, red);    // left, +x
    add_quad(mesh, {x1, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x1, y1, z0}, green);  // right, -x
}

/// Level-3 Menger sponge in the cube [lo, lo + size]: 8000 cells of a 27^3 grid, and only the
/// cell faces with an empty neighbour (18,048 quads), outward facing.
void add_menger_sponge(Mesh& mesh, Vec3 lo, float size, std::int32_t material) {
    constexpr int n = 27;
    const auto filled = [](int i, int j, int k) {
        if (i < 0 || j < 0 || k < 0 || i >= n || j >= n || k >= n) return false;
        for (int level = 0; level < 3; ++level, i /= 3, j /= 3, k /= 3)
            if ((i % 3 == 1) + (j % 3 == 1) + (k % 3 == 1) >= 2) return false;
        return true;
    };
    const float h = size / n;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                if (!filled(i, j, k)) continue;
                const Vec3 a = lo + Vec3{float(i), float(j), float(k)} * h, b = a + Vec3{h, h, h};
                if (!filled(i - 1, j, k)) add_quad(mesh, {a.x, a.y, a.z}, {a.x, a.y, b.z}, {a.x, b.y, b.z}, {a.x, b.y, a.z}, material);
                if (!filled(i + 1, j, k)) add_quad(mesh, {b.x, a.y, a.z}, {b.x, b.y, a.z}, {b.x, b.y, b.z}, {b.x, a.y, b.z}, material);
                if (!filled(i, j - 1, k)) add_quad(mesh, {a.x, a.y, a.z}, {b.x, a.y, a.z}, {b.x, a.y, b.z}, {a.x, a.y, b.z}, material);
                if (!filled(i, j + 1, k)) add_quad(mesh, {a.x, b.y, a.z}, {a.x, b.y, b.z}, {b.x, b.y, b.z}, {b.x, b.y, a.z}, material);
                if (!filled(i, j, k - 1)) add_quad(mesh, {a.x, a.y, a.z}, {a.x, b.y, a.z}, {b.x, b.y, a.z}, {b.x, a.y, a.z}, material);
                if (!filled(i, j, k + 1)) add_quad(mesh, {a.x, a.y, b.z}, {b.x, a.y, b.z}, {b.x, b.y, b.z}, {a.x, b.y, b.z}, material);
            }
}

Material make_material(const char* name, Vec3 kd) {
    Material m;
    m.name = name;
    m.diffuse = kd;
    return m;
}

}  // namespace

Scene make_default_render_scene() {
    Scene scene;
    scene.source = "built-in render scene";
    Material white = make_material("white", {0.73f, 0.73f, 0.73f});
    Material red = make_material("red", {0.63f, 0.065f, 0.05f});
    Material green = make_material("green", {0.14f, 0.45f, 0.091f});
    Material light = make_material("light", {0.0f, 0.0f, 0.0f});
    light.emission = {13.0f, 11.0f, 8.0f};
    Material sponge = make_material("sponge", {0.8f, 0.62f, 0.38f});
    Material glass = make_material("glass", {0.0f, 0.0f, 0.0f});
    glass.illum = 7;
    glass.ior = 1.5f;
    Material gold = make_material("gold", {0.0f, 0.0f, 0.0f});
    gold.illum = 3;
    gold.specular = {1.0f, 0.71f, 0.29f};
    gold.shininess = 150.0f;
    Material mirror = make_material("mirror", {0.0f, 0.0f, 0.0f});
    mirror.illum = 3;
    mirror.specular = {0.92f, 0.92f, 0.92f};
    mirror.shininess = 10000.0f;
    scene.materials = {white, red, green, light, sponge, glass, gold, mirror};

    Mesh room;
    room.name = "room";
    add_room(room, {-3.0f, 0.0f, -4.0f}, {3.0f, 4.0f, 3.5f}, 0, 1, 2);
    // The light: a quad just below the ceiling, front side (counter-clockwise) facing down.
    add_quad(room, {-0.8f, 3.98f, -1.8f}, {0.8f, 3.98f, -1.8f}, {0.8f, 3.98f, -0.2f}, {-0.8f, 3.98f, -0.2f}, 3);
    scene.meshes.push_back(std::move(room));

    Mesh menger;
    menger.name = "menger sponge";
    add_menger_sponge(menger, {-0.9f, 0.0f, -1.7f}, 1.8f, 4);
    scene.meshes.push_back(std::move(menger));

    const auto add_sphere = [&](const char* name, Vec3 center, float radius, std::int32_t material) {
        Mesh sphere = make_uv_sphere(center, radius, 96, 192);
        sphere.name = name;
        sphere.material_ids.assign(sphere.triangle_count(), material);
        scene.meshes.push_back(std::move(sphere));
    };
    add_sphere("glass sphere", {-1.15f, 0.5f, 1.3f}, 0.5f, 5);
    add_sphere("gold sphere", {1.75f, 0.6f, -0.6f}, 0.6f, 6);
    add_sphere("mirror sphere", {-2.1f, 0.7f, -2.6f}, 0.7f, 7);

    Camera camera;
    camera.eye = {0.0f, 1.55f, 3.3f};
    camera.target = {0.0f, 0.85f, -0.8f};
    camera.up = {0.0f, 1.0f, 0.0f};
    camera.fov_deg = 46.0f;
    scene.camera = camera;
    return scene;
}

DefaultSceneLens default_render_scene_lens() {
    // The sponge's front face (z = 0.1) lies about 3.2 along the optical axis.
    return {0.05f, 3.2f};
}

}  // namespace boxwood
