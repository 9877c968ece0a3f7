// Image regression (STYLE.md s.5, issue 3): the deterministic integrators (normals, depth,
// heatmap) render a small procedural scene at 64x64, one sample at each pixel centre, and the
// images must match the stored references in tests/image/ref/ within a tight threshold, for
// every accelerator and BVH builder (heatmap: default builder only, since the counts depend on
// the tree).
//
// The references come from the generator below, a disabled test run by
// scripts/make-image-refs (see tests/image/README.md): it writes PFM files (little-endian
// float32, rows bottom to top as PFM wants). Normals and depth are rendered by brute force
// (no tree involved), the heatmap by the default BVH.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "boxwood/geometry/procedural.h"
#include "boxwood/render/renderer.h"

namespace boxwood::render {
namespace {

constexpr int image_size = 64;

// ---------------------------------------------------------------------------------------------
// The scene: a ground quad, a back wall, a tilted card and three spheres of different sizes
// (one sunk into the ground, one in front of the card), seen slightly from above and off-axis
// so that no row or column of pixel centres runs along a symmetry line. The sky stays empty
// (misses are black). About 3.2k triangles, so brute force renders it in milliseconds.

/// A planar quad p0, p1, p2, p3 (counter-clockwise seen from its front) as two triangles.
Mesh quad(Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3) {
    Mesh m;
    m.name = "quad";
    for (Vec3 p : {p0, p1, p2, p3}) m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

Scene make_test_scene() {
    Scene scene;
    scene.source = "image regression scene";
    scene.meshes.push_back(quad({-3, 0, 2}, {3, 0, 2}, {3, 0, -3}, {-3, 0, -3}));         // ground, up
    scene.meshes.push_back(quad({-3, 0, -2.5f}, {3, 0, -2.5f}, {3, 2.5f, -2.5f}, {-3, 2.5f, -2.5f}));  // wall
    scene.meshes.push_back(quad({0.4f, 0.0f, -1.6f}, {1.6f, 0.0f, -1.1f}, {1.5f, 1.3f, -1.3f},
                                {0.3f, 1.2f, -1.8f}));                                      // tilted card
    scene.meshes.push_back(make_uv_sphere({-0.9f, 0.6f, -0.6f}, 0.6f, 16, 32));
    scene.meshes.push_back(make_uv_sphere({0.8f, 0.35f, -0.3f}, 0.35f, 12, 24));
    scene.meshes.push_back(make_uv_sphere({0.1f, -0.1f, 0.6f}, 0.4f, 14, 28));  // sunk into the ground
    return scene;
}

CameraParams test_camera() {
    CameraParams c;
    c.eye = {0.35f, 1.4f, 3.7f};
    c.target = {0.05f, 0.45f, -0.6f};
    c.up = {0, 1, 0};
    c.fov_deg = 50.0f;
    return c;
}

RenderOptions test_options() {
    RenderOptions o;
    o.width = o.height = image_size;
    o.spp = 1;
    o.sampler = SamplerKind::uniform;  // one sample at each pixel centre
    o.seed = 0;
    o.threads = 0;
    return o;
}

/// Renders the test scene with integrator `kind` at 64x64, one sample at each pixel centre.
Film render_one(const RenderScene& scene, IntegratorKind kind) {
    const RenderOptions options = test_options();
    const ThinLensCamera camera(test_camera(), options.width, options.height);
    IntegratorParams ip;
    ip.kind = kind;
    const auto integrator = make_integrator(scene, ip);
    return render(scene, camera, *integrator, options);
}

RenderScene build_scene(const BuildOptions& build) {
    return RenderScene::build(make_test_scene(), build, MaterialMapping::mtl, {});
}

// ---------------------------------------------------------------------------------------------
// References: PFM, "PF" (3 channels) or "Pf" (1 channel), width height, -1 (little endian),
// then float32 rows from the bottom of the image to the top.

struct Reference {
    int width = 0, height = 0, channels = 0;
    std::vector<float> values;  ///< row 0 at the top, `channels` floats per pixel
    float at(int x, int y, int c) const {
        return values[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(channels) + std::size_t(c)];
    }
};

std::filesystem::path reference_dir() {
    if (const char* dir = std::getenv("BOXWOOD_IMAGE_REF_DIR"); dir && *dir) return dir;
    return std::filesystem::path(__FILE__).parent_path() / "ref";
}

void write_pfm(const std::filesystem::path& path, const Film& film, int channels) {
    static_assert(sizeof(float) == 4);
    std::ostringstream out;
    out << (channels == 3 ? "PF" : "Pf") << "\n" << film.width << " " << film.height << "\n-1.0\n";
    std::string bytes = out.str();
    for (int y = film.height - 1; y >= 0; --y)
        for (int x = 0; x < film.width; ++x) {
            const Vec3 v = film.pixel(x, y);
            const float rgb[3] = {v.x, v.y, v.z};
            for (int c = 0; c < channels; ++c) {
                std::uint32_t bits;
                std::memcpy(&bits, &rgb[c], 4);
                for (int b = 0; b < 4; ++b) bytes.push_back(char((bits >> (8 * b)) & 0xffu));  // little endian
            }
        }
    const std::filesystem::path tmp = path.string() + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size()));
        if (!f) throw std::runtime_error("cannot write " + tmp.string());
    }
    std::filesystem::rename(tmp, path);
}

/// Reads a PFM written by write_pfm; on failure returns an empty reference and sets `error`.
Reference read_pfm(const std::filesystem::path& path, std::string& error) {
    Reference ref;
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        error = "cannot open " + path.string() + " (run scripts/make-image-refs to create the references)";
        return {};
    }
    std::string magic;
    double scale = 0;
    f >> magic >> ref.width >> ref.height >> scale;
    f.get();  // the single whitespace byte after the header
    ref.channels = magic == "PF" ? 3 : magic == "Pf" ? 1 : 0;
    if (!f || ref.channels == 0 || ref.width <= 0 || ref.height <= 0 || !(scale < 0)) {
        error = path.string() + ": not a little-endian PFM file";
        return {};
    }
    const std::size_t n = std::size_t(ref.width) * std::size_t(ref.height) * std::size_t(ref.channels);
    std::vector<unsigned char> bytes(4 * n);
    f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
    if (std::size_t(f.gcount()) != bytes.size()) {
        error = path.string() + ": truncated PFM data";
        return {};
    }
    ref.values.resize(n);
    const std::size_t row = std::size_t(ref.width) * std::size_t(ref.channels);
    for (int y = 0; y < ref.height; ++y)  // file row y is image row height-1-y
        for (std::size_t i = 0; i < row; ++i) {
            const unsigned char* b = &bytes[4 * (std::size_t(y) * row + i)];
            const std::uint32_t bits = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
                                       std::uint32_t(b[3]) << 24;
            std::memcpy(&ref.values[std::size_t(ref.height - 1 - y) * row + i], &bits, 4);
        }
    return ref;
}

/// Compares `film` with the reference `name`.pfm: every channel within `tolerance` (absolute).
/// Reports how many values are off, the worst pixel and the first few.
::testing::AssertionResult matches_reference(const Film& film, const std::string& name, float tolerance) {
    std::string error;
    const Reference ref = read_pfm(reference_dir() / (name + ".pfm"), error);
    if (!error.empty()) return ::testing::AssertionFailure() << error;
    if (ref.width != film.width || ref.height != film.height)
        return ::testing::AssertionFailure() << name << ": reference is " << ref.width << "x" << ref.height
                                             << ", image is " << film.width << "x" << film.height;
    int bad = 0;
    float worst = -1.0f, worst_got = 0.0f;
    int wx = 0, wy = 0, wc = 0;
    std::ostringstream first;
    const char* channel_names = ref.channels == 3 ? "RGB" : "V";
    for (int y = 0; y < film.height; ++y)
        for (int x = 0; x < film.width; ++x) {
            const Vec3 v = film.pixel(x, y);
            const float got[3] = {v.x, v.y, v.z};
            for (int c = 0; c < ref.channels; ++c) {
                const float want = ref.at(x, y, c);
                const float diff = std::fabs(got[c] - want);
                if (diff <= tolerance) continue;  // a NaN on either side fails too
                if (bad < 5)
                    first << "\n  pixel (" << x << ", " << y << ") channel " << channel_names[c] << ": got " << got[c]
                          << ", reference " << want << ", off by " << diff;
                ++bad;
                if (!(diff <= worst)) {
                    worst = diff;
                    worst_got = got[c];
                    wx = x;
                    wy = y;
                    wc = c;
                }
            }
        }
    if (bad == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << name << ": " << bad << " of " << ref.values.size() << " values differ from the reference by more than "
           << tolerance << "; worst at pixel (" << wx << ", " << wy << ") channel " << channel_names[wc] << ": got "
           << worst_got << ", reference " << ref.at(wx, wy, wc) << ", off by " << worst << " (pixel (0, 0) is the top left)"
           << "\n first ones:" << first.str()
           << "\n If the change is intended, regenerate with scripts/make-image-refs and have the diff reviewed.";
}

constexpr float normals_tolerance = 1e-4f;
constexpr float depth_tolerance = 1e-4f;
constexpr float heatmap_tolerance = 0.0f;  // counts are integers: exact

// ---------------------------------------------------------------------------------------------
// The generator (run by scripts/make-image-refs with --gtest_also_run_disabled_tests).

TEST(ImageRegressionGenerator, DISABLED_WriteReferences) {
    const std::filesystem::path dir = reference_dir();
    std::filesystem::create_directories(dir);
    BuildOptions brute;
    brute.accel = "brute";
    const RenderScene brute_scene = build_scene(brute);
    BuildOptions binary;  // the heatmap counts binary-tree nodes (the reference twin)
    binary.width = 2;
    const RenderScene bvh_scene = build_scene(binary);
    write_pfm(dir / "normals.pfm", render_one(brute_scene, IntegratorKind::normals), 3);
    write_pfm(dir / "depth.pfm", render_one(brute_scene, IntegratorKind::depth), 1);
    write_pfm(dir / "heatmap.pfm", render_one(bvh_scene, IntegratorKind::heatmap), 3);
    std::printf("wrote normals.pfm, depth.pfm, heatmap.pfm to %s\n", dir.string().c_str());
}

// ---------------------------------------------------------------------------------------------
// The regression tests.

TEST(ImageRegression, ReferencesAreTinyAndSane) {
    for (const char* name : {"normals", "depth", "heatmap"}) {
        const auto path = reference_dir() / (std::string(name) + ".pfm");
        ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing: run scripts/make-image-refs";
        EXPECT_LE(std::filesystem::file_size(path), 48u * 1024u + 64u) << path;
        std::string error;
        const Reference ref = read_pfm(path, error);
        ASSERT_TRUE(error.empty()) << error;
        EXPECT_EQ(ref.width, image_size);
        EXPECT_EQ(ref.height, image_size);
        // The scene must exercise the test: plenty of hits and some misses (the sky).
        int hits = 0;
        for (int y = 0; y < ref.height; ++y)
            for (int x = 0; x < ref.width; ++x) hits += ref.at(x, y, 0) != 0.0f || ref.at(x, y, ref.channels - 1) != 0.0f;
        EXPECT_GT(hits, image_size * image_size / 2) << name;
        EXPECT_LT(hits, image_size * image_size) << name;
    }
}

struct Combo {
    const char* accel;
    const char* builder;
};

class ImageRegressionAccel : public ::testing::TestWithParam<Combo> {};

TEST_P(ImageRegressionAccel, NormalsAndDepthMatchTheReferences) {
    BuildOptions build;
    build.accel = GetParam().accel;
    if (*GetParam().builder) build.builder = GetParam().builder;
    const RenderScene scene = build_scene(build);
    EXPECT_TRUE(matches_reference(render_one(scene, IntegratorKind::normals), "normals", normals_tolerance));
    EXPECT_TRUE(matches_reference(render_one(scene, IntegratorKind::depth), "depth", depth_tolerance));
}

INSTANTIATE_TEST_SUITE_P(AllStructures, ImageRegressionAccel,
                         ::testing::Values(Combo{"brute", ""}, Combo{"bvh", "median-alternate"},
                                           Combo{"bvh", "median-longest"}, Combo{"bvh", "sweep-sah"},
                                           Combo{"bvh", "binned-sah"}, Combo{"bvh", "sbvh"}),
                         [](const ::testing::TestParamInfo<Combo>& info) {
                             std::string name = std::string(info.param.accel) + "_" + info.param.builder;
                             for (char& c : name)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             if (name.back() == '_') name.pop_back();
                             return name;
                         });

TEST(ImageRegression, HeatmapOfTheBinaryBvhMatchesTheReference) {
    BuildOptions binary;  // node counts depend on the tree: the reference is the binary BVH's
    binary.width = 2;
    const RenderScene scene = build_scene(binary);
    EXPECT_TRUE(matches_reference(render_one(scene, IntegratorKind::heatmap), "heatmap", heatmap_tolerance));
}

TEST(ImageRegression, OneThreadAndAllThreadsGiveTheSameImages) {
    // The references are rendered on all cores; a single thread must give the same bits.
    const RenderScene scene = build_scene(BuildOptions{});
    RenderOptions options = test_options();
    const ThinLensCamera camera(test_camera(), options.width, options.height);
    for (IntegratorKind kind : {IntegratorKind::normals, IntegratorKind::depth, IntegratorKind::heatmap}) {
        IntegratorParams ip;
        ip.kind = kind;
        const auto integrator = make_integrator(scene, ip);
        options.threads = 1;
        const Film one = render(scene, camera, *integrator, options);
        options.threads = 0;
        const Film all = render(scene, camera, *integrator, options);
        EXPECT_EQ(one.rgb, all.rgb) << to_string(kind);
    }
}

}  // namespace
}  // namespace boxwood::render
