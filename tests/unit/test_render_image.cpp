// Integrators on tiny procedural scenes against analytic expectations: normals, depth, misses,
// ao in the open, front-face emitters, --max-depth 1, the furnace test, determinism across
// thread counts, and the MTL / glTF material mapping.
#include <gtest/gtest.h>

#include <cmath>

#include "boxwood/geometry/default_scene.h"
#include "boxwood/geometry/procedural.h"
#include "boxwood/render/renderer.h"

namespace boxwood::render {
namespace {

/// A square quad of half-size `half` at z = `z`, front face towards +z (or -z if `flipped`).
Mesh quad(float half, float z, bool flipped, std::int32_t material) {
    Mesh m;
    m.positions = {-half, -half, z, half, -half, z, half, half, z, -half, half, z};
    m.indices = flipped ? std::vector<std::uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3};
    m.material_ids = {material, material};
    return m;
}

struct TestScene {
    RenderScene scene;
    CameraParams camera;
    RenderOptions options;
};

Film run(const TestScene& s, const IntegratorParams& ip) {
    const ThinLensCamera cam(s.camera, s.options.width, s.options.height);
    const auto integrator = make_integrator(s.scene, ip);
    return render(s.scene, cam, *integrator, s.options);
}

TestScene quad_setup(float half, bool flipped = false, Vec3 emission = {}, Vec3 env = {}) {
    Scene scene;
    Material m;
    m.emission = emission;
    scene.materials = {m};
    scene.meshes.push_back(quad(half, -2.0f, flipped, 0));
    TestScene s;
    s.scene = RenderScene::build(scene, BuildOptions{}, MaterialMapping::mtl, env);
    s.camera.eye = {0, 0, 0};
    s.camera.target = {0, 0, -1};
    s.camera.fov_deg = 60;
    s.options.width = s.options.height = 64;
    s.options.spp = 1;
    s.options.sampler = SamplerKind::uniform;  // one sample at each pixel centre
    return s;
}

TEST(RenderImage, NormalsAndDepthOfAQuadMatchTheAnalyticImage) {
    const TestScene s = quad_setup(0.8f);
    IntegratorParams normals, depth;
    normals.kind = IntegratorKind::normals;
    depth.kind = IntegratorKind::depth;
    const Film n = run(s, normals), d = run(s, depth);
    const ThinLensCamera cam(s.camera, 64, 64);
    int hits = 0, misses = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const Ray r = cam.pinhole_ray(float(x) + 0.5f, float(y) + 0.5f);
            const float t = 2.0f / -r.dir.z;
            const Vec3 p = r.org + r.dir * t;
            const float margin = std::min(0.8f - std::fabs(p.x), 0.8f - std::fabs(p.y));
            if (std::fabs(margin) < 1e-3f) continue;
            if (margin > 0) {
                ++hits;
                EXPECT_EQ(n.pixel(x, y), (Vec3{0, 0, 1})) << x << "," << y;
                EXPECT_NEAR(d.pixel(x, y).x, t, 1e-5f * t) << x << "," << y;
            } else {
                ++misses;
                EXPECT_EQ(n.pixel(x, y), (Vec3{0, 0, 0}));  // misses are black
                EXPECT_EQ(d.pixel(x, y), (Vec3{0, 0, 0}));
            }
        }
    EXPECT_GT(hits, 1000);
    EXPECT_GT(misses, 500);
}

TEST(RenderImage, NormalsOfASphereMatchTheAnalyticNormal) {
    Scene scene;
    scene.meshes.push_back(make_uv_sphere({0, 0, -3}, 1.0f, 64, 128));
    TestScene s;
    s.scene = RenderScene::build(scene, BuildOptions{}, MaterialMapping::mtl, {});
    s.camera.eye = {0, 0, 0};
    s.camera.target = {0, 0, -1};
    s.camera.fov_deg = 45;
    s.options.width = s.options.height = 64;
    s.options.spp = 1;
    s.options.sampler = SamplerKind::uniform;
    IntegratorParams ip;
    ip.kind = IntegratorKind::normals;
    const Film f = run(s, ip);
    const ThinLensCamera cam(s.camera, 64, 64);
    int hits = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const Ray r = cam.pinhole_ray(float(x) + 0.5f, float(y) + 0.5f);
            // Analytic ray-sphere hit.
            const Vec3 oc = r.org - Vec3{0, 0, -3};
            const float b = dot(oc, r.dir), c = dot(oc, oc) - 1.0f, disc = b * b - c;
            if (disc < 0.05f) continue;  // skip the silhouette (tessellation)
            const Vec3 p = r.org + r.dir * (-b - std::sqrt(disc));
            const Vec3 expected = p - Vec3{0, 0, -3};
            EXPECT_GT(dot(f.pixel(x, y), expected), 0.995f) << x << "," << y;  // outward, CCW front side
            ++hits;
        }
    EXPECT_GT(hits, 300);
}

TEST(RenderImage, HeatmapAndAoAreBlackOnMissesAndAoIsOneInTheOpen) {
    const TestScene s = quad_setup(0.8f);
    IntegratorParams ao, heat;
    ao.kind = IntegratorKind::ao;
    heat.kind = IntegratorKind::heatmap;
    TestScene s4 = quad_setup(0.8f);
    s4.options.spp = 16;
    s4.options.sampler = SamplerKind::sobol;
    const Film a = run(s4, ao), h = run(s, heat);
    EXPECT_EQ(a.pixel(0, 0), (Vec3{0, 0, 0}));
    EXPECT_EQ(h.pixel(0, 0), (Vec3{0, 0, 0}));
    EXPECT_EQ(a.pixel(32, 32), (Vec3{1, 1, 1}));  // nothing above a lone quad
    EXPECT_GT(h.pixel(32, 32).x, 0.0f);
    EXPECT_EQ(h.pixel(32, 32).x, h.pixel(32, 32).y + h.pixel(32, 32).z);  // nodes + triangles
}

TEST(RenderImage, EmittersShineFromTheirFrontFaceOnly) {
    IntegratorParams ip;
    ip.max_depth = 1;
    const Film front = run(quad_setup(0.8f, false, {2, 3, 4}), ip);
    const Film back = run(quad_setup(0.8f, true, {2, 3, 4}), ip);
    EXPECT_EQ(front.pixel(32, 32), (Vec3{2, 3, 4}));
    EXPECT_EQ(back.pixel(32, 32), (Vec3{0, 0, 0}));
}

TEST(RenderImage, MaxDepthOneShowsOnlyEmittersAndTheEnvironment) {
    IntegratorParams ip;
    ip.max_depth = 1;
    const Film f = run(quad_setup(0.8f, false, {}, {0.5f, 0.5f, 0.5f}), ip);
    EXPECT_EQ(f.pixel(32, 32), (Vec3{0, 0, 0}));        // diffuse, lit only indirectly
    EXPECT_EQ(f.pixel(0, 0), (Vec3{0.5f, 0.5f, 0.5f}));  // a miss shows the environment
    ip.max_depth = 2;
    const Film g = run(quad_setup(0.8f, false, {}, {0.5f, 0.5f, 0.5f}), ip);
    EXPECT_GT(g.pixel(32, 32).x, 0.0f);
}

/// A sphere of `material` inside a uniform environment of radiance 1: every pixel must be 1.
void furnace(const Material& material, float tolerance) {
    Scene scene;
    scene.materials = {material};
    Mesh sphere = make_uv_sphere({0, 0, -3}, 1.0f, 48, 96);
    sphere.material_ids.assign(sphere.triangle_count(), 0);
    scene.meshes.push_back(std::move(sphere));
    TestScene s;
    s.scene = RenderScene::build(scene, BuildOptions{}, MaterialMapping::mtl, {1, 1, 1});
    s.camera.eye = {0, 0, 0};
    s.camera.target = {0, 0, -1};
    s.camera.fov_deg = 40;
    s.options.width = s.options.height = 24;
    s.options.spp = 64;
    IntegratorParams ip;
    ip.max_depth = 200;
    const Film f = run(s, ip);
    double sum = 0;
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
            const Vec3 v = f.pixel(x, y);
            sum += v.x;
            EXPECT_NEAR(v.x, 1.0f, 0.15f) << x << "," << y;
            EXPECT_EQ(v.x, v.y);
        }
    EXPECT_NEAR(sum / (24 * 24), 1.0, tolerance);
}

TEST(RenderImage, FurnaceDiffuseAlbedoOneSphereRendersOne) {
    Material white;
    white.diffuse = {1, 1, 1};
    furnace(white, 0.01);
}

TEST(RenderImage, FurnaceGlassSphereRendersOne) {
    Material glass;
    glass.illum = 7;
    glass.ior = 1.5f;
    furnace(glass, 0.02);
}

TEST(RenderImage, BitIdenticalAtOneAndTwoThreads) {
    TestScene s;
    s.scene = RenderScene::build(make_default_render_scene(), BuildOptions{}, MaterialMapping::mtl, {});
    const Camera c = *make_default_render_scene().camera;
    s.camera.eye = c.eye;
    s.camera.target = c.target;
    s.camera.fov_deg = c.fov_deg;
    s.camera.aperture = 0.05f;
    s.camera.focus_distance = 3.2f;
    s.options.width = 40;
    s.options.height = 30;
    s.options.spp = 4;
    s.options.tile_size = 8;
    for (auto [kind, sampler, rng] : {std::tuple{IntegratorKind::path, SamplerKind::sobol, RngKind::counter},
                                      std::tuple{IntegratorKind::path, SamplerKind::random, RngKind::mt19937},
                                      std::tuple{IntegratorKind::ao, SamplerKind::random, RngKind::pcg},
                                      std::tuple{IntegratorKind::heatmap, SamplerKind::halton, RngKind::counter}}) {
        IntegratorParams ip;
        ip.kind = kind;
        s.options.sampler = sampler;
        s.options.rng = rng;
        s.options.threads = 1;
        const Film one = run(s, ip);
        s.options.threads = 2;
        const Film two = run(s, ip);
        EXPECT_EQ(one.rgb, two.rgb) << to_string(kind) << " " << to_string(sampler);
        double total = 0;
        for (float v : one.rgb) total += v;
        EXPECT_GT(total, 0.0);
    }
}

TEST(RenderImage, CancelledRenderReturnsAPartialFilm) {
    TestScene s = quad_setup(0.8f);
    std::atomic<bool> cancel{true};
    RenderControl control;
    control.cancel = &cancel;
    RenderStats stats;
    const ThinLensCamera cam(s.camera, 64, 64);
    IntegratorParams ip;
    ip.kind = IntegratorKind::normals;
    const auto integrator = make_integrator(s.scene, ip);
    const Film f = render(s.scene, cam, *integrator, s.options, &stats, control);
    EXPECT_FALSE(stats.complete);
    EXPECT_EQ(f.width, 64);
}

TEST(RenderMaterial, MtlAndGltfMapping) {
    Material m;
    EXPECT_EQ(map_mtl_material(m).kind, BsdfKind::diffuse);
    m.specular = {0.5f, 0.5f, 0.5f};
    m.shininess = 100;
    EXPECT_EQ(map_mtl_material(m).kind, BsdfKind::plastic);
    EXPECT_NEAR(map_mtl_material(m).alpha, std::sqrt(2.0f / 102.0f), 1e-6f);
    m.illum = 3;
    EXPECT_EQ(map_mtl_material(m).kind, BsdfKind::conductor);
    m.shininess = 1000;
    EXPECT_EQ(map_mtl_material(m).kind, BsdfKind::mirror);
    m.illum = 7;
    EXPECT_EQ(map_mtl_material(m).kind, BsdfKind::dielectric);
    Material g;
    g.metallic = 1;
    g.roughness = 0.5f;
    EXPECT_EQ(map_gltf_material(g).kind, BsdfKind::conductor);
    EXPECT_NEAR(map_gltf_material(g).alpha, 0.25f, 1e-6f);
    g.metallic = 0;
    EXPECT_EQ(map_gltf_material(g).kind, BsdfKind::plastic);
    g.roughness = 1;
    EXPECT_EQ(map_gltf_material(g).kind, BsdfKind::diffuse);
}

}  // namespace
}  // namespace boxwood::render
