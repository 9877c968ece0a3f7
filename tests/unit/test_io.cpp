// Unit tests for scene import (OBJ/MTL, PLY, glTF/GLB): the shared scenes' triangle counts,
// exact geometry and primitive order of small synthetic files, and one test per bad input.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

#include "boxwood/core/byte_size.h"
#include "boxwood/core/error.h"
#include "boxwood/io/import.h"
#include "test_support.h"

namespace boxwood {
namespace {

namespace fs = std::filesystem;
using test::temp_dir;
using test::write_file;

// ---------------------------------------------------------------- helpers

/// Asserts that loading `path` throws exactly `E` and that the one-line message contains the
/// file name and every given fragment (e.g. ":3:" for a line number).
template <class E>
void expect_load_error(const std::string& path, std::initializer_list<std::string> fragments = {}) {
    try {
        load_scene(path);
        ADD_FAILURE() << "no exception for " << path;
    } catch (const E& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(fs::path(path).filename().string()), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << "message is not one line: " << what;
        for (const std::string& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type for " << path << ": " << e.what();
    }
}

void expect_triangle(const Triangle& t, Vec3 a, Vec3 b, Vec3 c) {
    EXPECT_EQ(t.p0, a);
    EXPECT_EQ(t.p1, b);
    EXPECT_EQ(t.p2, c);
}

/// Material id of every triangle in primitive-id order (-1 where a mesh has none).
std::vector<int> material_ids_in_order(const Scene& s) {
    std::vector<int> out;
    for (const Mesh& m : s.meshes)
        for (std::size_t t = 0; t < m.triangle_count(); ++t) out.push_back(m.material_ids.empty() ? -1 : m.material_ids[t]);
    return out;
}

void put_u8(std::string& s, unsigned v) { s += char(v & 0xFF); }
void put_u32(std::string& s, std::uint32_t v, bool big) {
    for (int i = 0; i < 4; ++i) s += char((v >> (8 * (big ? 3 - i : i))) & 0xFF);
}
void put_f32(std::string& s, float f, bool big) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    put_u32(s, u, big);
}
void put_u16(std::string& s, std::uint16_t v) { s += char(v & 0xFF), s += char(v >> 8); }

std::string base64(const std::string& in) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        std::uint32_t n = (std::uint8_t(in[i]) << 16) | (std::uint8_t(in[i + 1]) << 8) | std::uint8_t(in[i + 2]);
        for (int k = 3; k >= 0; --k) out += table[(n >> (6 * k)) & 63];
    }
    if (i + 1 == in.size()) {
        std::uint32_t n = std::uint8_t(in[i]) << 16;
        out += table[(n >> 18) & 63], out += table[(n >> 12) & 63], out += "==";
    } else if (i + 2 == in.size()) {
        std::uint32_t n = (std::uint8_t(in[i]) << 16) | (std::uint8_t(in[i + 1]) << 8);
        out += table[(n >> 18) & 63], out += table[(n >> 12) & 63], out += table[(n >> 6) & 63], out += '=';
    }
    return out;
}

std::string garbage(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::string s(n, '\0');
    for (char& c : s) c = char(rng() & 0xFF);
    return s;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
    std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
}

// ---------------------------------------------------------------- shared scenes

struct SharedScene {
    const char* file;
    std::size_t triangles;
};

TEST(IoSharedScenes, TriangleCountsMatchTheReadme) {
    // The two biggest (stanford_dragon.ply 871,414 and iceland_sw_terrain.ply 2,472,341) are
    // left to DISABLED_LoadTimes for time.
    const SharedScene scenes[] = {
        {"suzanne.obj", 968},          {"viva_balloon/scene.gltf", 35698},    {"stanford_bunny.obj", 69451},
        {"sibenik.obj", 80479},        {"sd_macross_diorama.glb", 102822},    {"stanford_dragon_res2.ply", 202520},
        {"igea.ply", 268686},
    };
    for (const SharedScene& s : scenes) {
        Scene scene = load_scene(test::scene_path(s.file));
        EXPECT_EQ(scene.triangle_count(), s.triangles) << s.file;
        EXPECT_EQ(scene.source, test::scene_path(s.file));
    }
}

TEST(IoSharedScenes, BoundsMatchTheReadme) {
    BBox b = load_scene(test::scene_path("stanford_bunny.obj")).bounds();
    EXPECT_NEAR(b.lo.x, -0.0947, 1e-4);
    EXPECT_NEAR(b.hi.y, 0.1873, 1e-4);
    BBox d = load_scene(test::scene_path("sd_macross_diorama.glb")).bounds();  // after node transforms
    EXPECT_NEAR(d.lo.x, -2.656, 1e-3);
    EXPECT_NEAR(d.hi.z, 2.235, 1e-3);
    Scene balloon = load_scene(test::scene_path("viva_balloon/scene.gltf"));
    BBox v = balloon.bounds();
    EXPECT_NEAR(v.lo.z, -0.286, 1e-3);
    EXPECT_NEAR(v.hi.y, 0.908, 1e-3);
    bool any_texture = false;
    for (const Material& m : balloon.materials)
        if (!m.diffuse_texture.empty()) {
            any_texture = true;
            EXPECT_NE(m.diffuse_texture.find("viva_balloon"), std::string::npos) << m.diffuse_texture;
        }
    EXPECT_TRUE(any_texture);
}

// Prints (does not assert) load times; run with --gtest_also_run_disabled_tests.
TEST(IoSharedScenes, DISABLED_LoadTimes) {
    const SharedScene scenes[] = {
        {"stanford_bunny.obj", 69451},       {"sibenik.obj", 80479},           {"viva_balloon/scene.gltf", 35698},
        {"sd_macross_diorama.glb", 102822},  {"stanford_dragon_res2.ply", 202520}, {"stanford_dragon.ply", 871414},
        {"iceland_sw_terrain.ply", 2472341},
    };
    for (const SharedScene& s : scenes) {
        double best = 1e30;
        std::size_t triangles = 0;
        for (int rep = 0; rep < 3; ++rep) {
            auto t0 = std::chrono::steady_clock::now();
            triangles = load_scene(test::scene_path(s.file)).triangle_count();
            best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        EXPECT_EQ(triangles, s.triangles) << s.file;
        std::fprintf(stderr, "%-28s %9zu triangles  %.3f s  %.3f s per million triangles\n", s.file, triangles, best,
                     best / (double(triangles) / 1e6));
    }
}

// ---------------------------------------------------------------- OBJ

const char* const group_obj =
    "# faces in several groups and materials; group A reappears at the end\n"
    "mtllib m.mtl\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n"
    "v 0.5 1.5 0\n"
    "v 2 0 0\n"
    "g A\n"
    "usemtl red\n"
    "f 1 2 3\n"
    "g B\n"
    "usemtl green\n"
    "f 1 2 3 4\n"
    "usemtl red\n"
    "f 2 6 3\n"
    "o thing\n"
    "f -6 -5 -4 -3 -2\n"
    "g A\n"
    "usemtl green\n"
    "f 6 3 2\n";

const char* const group_mtl =
    "newmtl green\n"
    "Kd 0 1 0\n"
    "Ke 1 2 3\n"
    "newmtl red\n"
    "Kd 1 0 0\n"
    "Ks 0.5 0.25 0.125\n"
    "Ns 10\n"
    "Ni 1.3\n"
    "d 0.9\n"
    "illum 3\n"
    "map_Kd tex/red.png\n";

TEST(IoObj, FaceOrderFollowsTheFileAcrossGroupsObjectsAndMaterials) {
    std::string dir = temp_dir("io_obj_groups");
    write_file(dir + "/scene.obj", group_obj);
    write_file(dir + "/m.mtl", group_mtl);
    Scene s = load_scene(dir + "/scene.obj");

    const Vec3 p1{0, 0, 0}, p2{1, 0, 0}, p3{1, 1, 0}, p4{0, 1, 0}, p5{0.5f, 1.5f, 0}, p6{2, 0, 0};
    std::vector<Triangle> t = s.triangles();
    ASSERT_EQ(t.size(), 8u);
    expect_triangle(t[0], p1, p2, p3);  // g A
    expect_triangle(t[1], p1, p2, p3);  // g B: quad fanned (v0, v1, v2), (v0, v2, v3)
    expect_triangle(t[2], p1, p3, p4);
    expect_triangle(t[3], p2, p6, p3);  // still B, usemtl red
    expect_triangle(t[4], p1, p2, p3);  // o thing: pentagon from negative indices, fanned
    expect_triangle(t[5], p1, p3, p4);
    expect_triangle(t[6], p1, p4, p5);
    expect_triangle(t[7], p6, p3, p2);  // g A again, last in the file and last in prim order

    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[0].name, "green");
    EXPECT_EQ(s.materials[1].name, "red");
    const int g = 0, r = 1;
    EXPECT_EQ(material_ids_in_order(s), (std::vector<int>{r, g, g, r, r, r, r, g}));

    std::vector<std::string> names;
    for (const Mesh& m : s.meshes) names.push_back(m.name);
    EXPECT_EQ(names, (std::vector<std::string>{"A", "B", "thing", "A"}));
}

TEST(IoObj, MtlMaterialsAreKept) {
    std::string dir = temp_dir("io_obj_mtl");
    write_file(dir + "/scene.obj", group_obj);
    write_file(dir + "/m.mtl", group_mtl);
    Scene s = load_scene(dir + "/scene.obj");
    ASSERT_EQ(s.materials.size(), 2u);
    const Material& red = s.materials[1];
    EXPECT_EQ(red.diffuse, (Vec3{1, 0, 0}));
    EXPECT_EQ(red.specular, (Vec3{0.5f, 0.25f, 0.125f}));
    EXPECT_FLOAT_EQ(red.shininess, 10.0f);
    EXPECT_FLOAT_EQ(red.ior, 1.3f);
    EXPECT_FLOAT_EQ(red.dissolve, 0.9f);
    EXPECT_EQ(red.illum, 3);
    EXPECT_EQ(fs::path(red.diffuse_texture), (fs::path(dir) / "tex/red.png").lexically_normal());
    EXPECT_EQ(s.materials[0].emission, (Vec3{1, 2, 3}));
    EXPECT_TRUE(s.materials[0].diffuse_texture.empty());
}

TEST(IoObj, NormalsAndUvsAreDeindexed) {
    std::string dir = temp_dir("io_obj_attributes");
    write_file(dir + "/a.obj",
               "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
               "vt 0 0\nvt 1 0\nvt 0 1\n"
               "vn 0 0 1\nvn 0 0 -1\n"
               "f 1/1/1 2/2/1 3/3/1\n"
               "f 1/1/2 3/3/2 2/2/2\n");
    Scene s = load_scene(dir + "/a.obj");
    ASSERT_EQ(s.meshes.size(), 1u);
    const Mesh& m = s.meshes[0];
    EXPECT_EQ(m.vertex_count(), 6u);  // each position appears with two different normals
    ASSERT_EQ(m.normals.size(), 18u);
    ASSERT_EQ(m.uvs.size(), 12u);
    EXPECT_EQ(m.indices, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(m.normals[2], 1.0f);
    EXPECT_EQ(m.normals[3 * 3 + 2], -1.0f);
    EXPECT_EQ(m.uvs[2 * 1], 1.0f);  // vertex 1 has vt 2 = (1, 0)
    EXPECT_EQ(m.position(4), (Vec3{0, 1, 0}));
    EXPECT_TRUE(m.material_ids.empty());
}

TEST(IoObj, MissingMtlGivesDefaultMaterials) {
    std::string dir = temp_dir("io_obj_missing_mtl");
    write_file(dir + "/a.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n");
    Scene s = load_scene(dir + "/a.obj");
    EXPECT_EQ(s.triangle_count(), 1u);
    EXPECT_TRUE(s.materials.empty());
    EXPECT_EQ(material_ids_in_order(s), (std::vector<int>{-1}));
}

TEST(IoObj, DegenerateTrianglesStay) {
    std::string dir = temp_dir("io_obj_degenerate");
    write_file(dir + "/a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 1\nf 1 2 3\n");
    EXPECT_EQ(load_scene(dir + "/a.obj").triangle_count(), 2u);
}

TEST(IoObj, CrlfAndLoneCrLineEndsCountLines) {
    std::string dir = temp_dir("io_obj_crlf");
    write_file(dir + "/ok.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n");
    EXPECT_EQ(load_scene(dir + "/ok.obj").triangle_count(), 1u);
    write_file(dir + "/bad.obj", "v 0 0 0\r\nv 1 0 0\rv 0 1\r\nf 1 2 3\r\n");
    expect_load_error<ParseError>(dir + "/bad.obj", {"bad.obj:3:"});
}

// One test per bad input: the exception type and a message naming the file (and line).
TEST(IoObjErrors, MissingFileIsIoError) {
    expect_load_error<IoError>(temp_dir("io_obj_missing") + "/nothing_here.obj");
}
TEST(IoObjErrors, DirectoryIsIoError) {
    std::string dir = temp_dir("io_obj_dir");
    fs::create_directories(dir + "/folder.obj");
    expect_load_error<IoError>(dir + "/folder.obj", {"directory"});
}
TEST(IoObjErrors, EmptyFile) {
    std::string dir = temp_dir("io_obj_empty");
    write_file(dir + "/empty.obj", "");
    expect_load_error<ParseError>(dir + "/empty.obj", {"empty"});
}
TEST(IoObjErrors, NoTriangles) {
    std::string dir = temp_dir("io_obj_no_tris");
    write_file(dir + "/points.obj", "v 0 0 0\nv 1 0 0\n# no faces\n");
    expect_load_error<ParseError>(dir + "/points.obj", {"no triangles"});
}
TEST(IoObjErrors, BinaryGarbage) {
    std::string dir = temp_dir("io_obj_garbage");
    write_file(dir + "/garbage.obj", garbage(4096, 1));
    expect_load_error<ParseError>(dir + "/garbage.obj");
}
TEST(IoObjErrors, TooFewCoordinates) {
    std::string dir = temp_dir("io_obj_few");
    write_file(dir + "/few.obj", "v 0 0 0\nv 1 0 0\nv 1 2\nf 1 2 3\n");
    expect_load_error<ParseError>(dir + "/few.obj", {"few.obj:3:", "3 numbers"});
}
TEST(IoObjErrors, NonNumericCoordinate) {
    std::string dir = temp_dir("io_obj_word");
    write_file(dir + "/word.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n");
    expect_load_error<ParseError>(dir + "/word.obj", {"word.obj:2:", "zero"});
}
TEST(IoObjErrors, NonNumericFaceIndex) {
    std::string dir = temp_dir("io_obj_face_word");
    write_file(dir + "/face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n");
    expect_load_error<ParseError>(dir + "/face.obj", {"face.obj:4:", "'x'"});
}
TEST(IoObjErrors, NanCoordinate) {
    std::string dir = temp_dir("io_obj_nan");
    write_file(dir + "/nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_load_error<ParseError>(dir + "/nan.obj", {"nan.obj:2:", "non-finite"});
}
TEST(IoObjErrors, OverflowingCoordinate) {
    std::string dir = temp_dir("io_obj_inf");
    write_file(dir + "/big.obj", "v 0 0 0\nv 1 0 0\nv 1e999 1 0\nf 1 2 3\n");
    expect_load_error<ParseError>(dir + "/big.obj", {"big.obj:3:", "non-finite"});
    write_file(dir + "/float_max.obj", "v 0 0 0\nv 1 0 0\nv 1e39 1 0\nf 1 2 3\n");  // finite double, not a float
    expect_load_error<ParseError>(dir + "/float_max.obj", {"float_max.obj:3:"});
}
TEST(IoObjErrors, PositiveIndexOutOfRange) {
    std::string dir = temp_dir("io_obj_oor");
    write_file(dir + "/oor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    expect_load_error<ParseError>(dir + "/oor.obj", {"oor.obj:4:", "out of range"});
}
TEST(IoObjErrors, NegativeIndexOutOfRange) {
    std::string dir = temp_dir("io_obj_neg");
    // -4 would be valid once a 4th vertex exists; relative indices count only what came before.
    write_file(dir + "/neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\nv 1 1 1\n");
    expect_load_error<ParseError>(dir + "/neg.obj", {"neg.obj:4:", "out of range"});
}
TEST(IoObjErrors, ZeroIndex) {
    std::string dir = temp_dir("io_obj_zero");
    write_file(dir + "/zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    expect_load_error<ParseError>(dir + "/zero.obj", {"zero.obj:4:"});
}
TEST(IoObjErrors, NormalIndexOutOfRange) {
    std::string dir = temp_dir("io_obj_vn");
    write_file(dir + "/vn.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n");
    expect_load_error<ParseError>(dir + "/vn.obj", {"vn.obj:5:", "normal"});
}
TEST(IoObjErrors, FaceWithTwoVertices) {
    std::string dir = temp_dir("io_obj_two");
    write_file(dir + "/two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
    expect_load_error<ParseError>(dir + "/two.obj", {"two.obj:3:"});
}
TEST(IoObjErrors, MtllibEscapingWithDotDot) {
    std::string dir = temp_dir("io_obj_escape");
    fs::create_directories(dir + "/scene");
    write_file(dir + "/outside.mtl", "newmtl x\nKd 1 1 1\n");
    write_file(dir + "/scene/a.obj", "v 0 0 0\nmtllib ../outside.mtl\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_load_error<ParseError>(dir + "/scene/a.obj", {"a.obj:2:", "refusing path escaping the scene folder"});
}
TEST(IoObjErrors, MtllibAbsolutePath) {
    std::string dir = temp_dir("io_obj_absolute");
    write_file(dir + "/a.obj", "mtllib /etc/passwd\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_load_error<ParseError>(dir + "/a.obj", {"a.obj:1:", "refusing path escaping the scene folder"});
}
TEST(IoObjErrors, MtllibSymlinkEscape) {
    std::string dir = temp_dir("io_obj_symlink");
    fs::create_directories(dir + "/scene");
    write_file(dir + "/outside.mtl", "newmtl x\nKd 1 1 1\n");
    fs::create_symlink(fs::absolute(dir + "/outside.mtl"), dir + "/scene/link.mtl");
    write_file(dir + "/scene/a.obj", "mtllib link.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_load_error<ParseError>(dir + "/scene/a.obj", {"a.obj:1:", "refusing path escaping the scene folder"});
}
TEST(IoObjErrors, MapKdEscaping) {
    std::string dir = temp_dir("io_obj_map_kd");
    write_file(dir + "/a.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n");
    write_file(dir + "/m.mtl", "newmtl x\nKd 1 1 1\nmap_Kd ../../secret.png\n");
    expect_load_error<ParseError>(dir + "/a.obj", {"m.mtl", "refusing path escaping the scene folder"});
}

// ---------------------------------------------------------------- PLY

const Vec3 ply_points[5] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 1.5f, -2.25f}};

/// Binary PLY with an extra uchar vertex property, a quad, a triangle and a pentagon.
std::string binary_ply(bool big) {
    std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\ncomment written byte by byte\nelement vertex 5\nproperty float x\nproperty float y\n"
                    "property float z\nproperty uchar red\nelement face 3\nproperty list uchar int vertex_indices\n"
                    "end_header\n";
    for (const Vec3& p : ply_points) {
        put_f32(s, p.x, big), put_f32(s, p.y, big), put_f32(s, p.z, big);
        put_u8(s, 200);
    }
    auto face = [&](std::initializer_list<std::uint32_t> ids) {
        put_u8(s, unsigned(ids.size()));
        for (std::uint32_t i : ids) put_u32(s, i, big);
    };
    face({0, 1, 2, 3});
    face({4, 3, 2});
    face({0, 1, 2, 4, 3});
    return s;
}

void expect_ply_geometry(const Scene& s) {
    ASSERT_EQ(s.meshes.size(), 1u);
    const Mesh& m = s.meshes[0];
    ASSERT_EQ(m.vertex_count(), 5u);
    for (std::uint32_t v = 0; v < 5; ++v) EXPECT_EQ(m.position(v), ply_points[v]) << v;
    EXPECT_EQ(m.indices, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3,  // quad fanned
                                                     4, 3, 2,            // triangle
                                                     0, 1, 2, 0, 2, 4, 0, 4, 3}));  // pentagon fanned
}

TEST(IoPly, BinaryLittleEndian) {
    std::string dir = temp_dir("io_ply_le");
    write_file(dir + "/le.ply", binary_ply(false));
    expect_ply_geometry(load_scene(dir + "/le.ply"));
}
TEST(IoPly, BinaryBigEndian) {
    std::string dir = temp_dir("io_ply_be");
    write_file(dir + "/be.ply", binary_ply(true));
    expect_ply_geometry(load_scene(dir + "/be.ply"));
}
TEST(IoPly, Ascii) {
    std::string dir = temp_dir("io_ply_ascii");
    write_file(dir + "/a.ply",
               "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
               "element face 3\nproperty list uchar int vertex_indices\nend_header\n"
               "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 1.5 -2.25\n"
               "4 0 1 2 3\n3 4 3 2\n5 0 1 2 4 3\n");
    expect_ply_geometry(load_scene(dir + "/a.ply"));
}
TEST(IoPly, AsciiCrlfAndDoubleCoordinates) {
    std::string dir = temp_dir("io_ply_crlf");
    write_file(dir + "/d.ply",
               "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty double x\r\nproperty double y\r\n"
               "property double z\r\nelement face 1\r\nproperty list uchar uint vertex_indices\r\nend_header\r\n"
               "0 0 0\r\n+1.5 0 0\r\n0 -.25 1e-3\r\n3 0 1 2\r\n");
    Scene s = load_scene(dir + "/d.ply");
    ASSERT_EQ(s.triangle_count(), 1u);
    EXPECT_EQ(s.meshes[0].position(1), (Vec3{1.5f, 0, 0}));
    EXPECT_EQ(s.meshes[0].position(2), (Vec3{0, -0.25f, 0.001f}));
}

std::string ascii_ply_header(int vertices, int faces) {
    return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
           "\nproperty list uchar int vertex_indices\nend_header\n";
}

TEST(IoPly, AsciiBodyWithOldMacLineEnds) {
    // In the body a lone "\r" ends a line, for assimp and for boxwood's check alike.
    std::string dir = temp_dir("io_ply_cr");
    write_file(dir + "/cr.ply", ascii_ply_header(3, 1) + "0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r");
    const Scene s = load_scene(dir + "/cr.ply");
    ASSERT_EQ(s.triangle_count(), 1u);
    EXPECT_EQ(s.meshes[0].position(2), (Vec3{0, 1, 0}));
    // A header with lone "\r" line ends is refused with a message that says so.
    std::string header = ascii_ply_header(3, 1);
    for (char& c : header) c = c == '\n' ? '\r' : c;
    write_file(dir + "/all_cr.ply", header + "0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r");
    expect_load_error<ParseError>(dir + "/all_cr.ply", {"all_cr.ply:1:", "lone \\r"});
}

TEST(IoPlyErrors, LinesThatAssimpWouldSplitDifferently) {
    // Each of these would shift assimp's records against the ones boxwood checked: a header line
    // that assimp ends at a lone "\r" or a form feed, a blank line in the body (an empty record
    // for assimp), and two line ends in a row (assimp then drops the next line).
    std::string dir = temp_dir("io_ply_split_lines");
    const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    std::string cr_header = ascii_ply_header(3, 1);
    cr_header.insert(cr_header.find("element face"), "comment x\relement junk 4000000000\n");
    write_file(dir + "/cr_header.ply", cr_header + body);
    expect_load_error<ParseError>(dir + "/cr_header.ply", {"cr_header.ply:7:", "carriage return or form feed"});
    std::string ff_header = ascii_ply_header(3, 1);
    ff_header.insert(ff_header.find("element face"), "comment x\felement junk 4000000000\n");
    write_file(dir + "/ff_header.ply", ff_header + body);
    expect_load_error<ParseError>(dir + "/ff_header.ply", {"ff_header.ply:7:", "carriage return or form feed"});
    write_file(dir + "/blank.ply", ascii_ply_header(3, 1) + "0 0 0\n\n1 0 0\n0 1 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/blank.ply", {"blank.ply:11:", "blank line", "vertex 1"});
    write_file(dir + "/cr_cr.ply", ascii_ply_header(3, 1) + "0 0 0\n1 0 0\n0 1 0\r\r3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/cr_cr.ply", {"cr_cr.ply:13:", "blank line", "face 0"});
    write_file(dir + "/spaces.ply", ascii_ply_header(3, 1) + "0 0 0\n   \n1 0 0\n0 1 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/spaces.ply", {"spaces.ply:11:", "blank line"});
    // Trailing blank lines after the last record are harmless: assimp stops at the declared count.
    write_file(dir + "/trailing.ply", ascii_ply_header(3, 1) + body + "\n\n\r\n");
    EXPECT_EQ(load_scene(dir + "/trailing.ply").triangle_count(), 1u);
}

TEST(IoPlyErrors, RecordSplitByALoneCarriageReturn) {
    // Found by fuzz_ply (campaign part 5): "0 1 \r4294967295" passed as one vertex record, but
    // assimp reads the "\r" as a line end, so every later value shifted by one and it took a
    // coordinate for a face's list count and tried to allocate 32 GiB. Now a short record.
    std::string dir = temp_dir("io_ply_lone_cr");
    write_file(dir + "/split.ply", ascii_ply_header(3, 1) + "0 0 0\n1 0\r0\n0 1 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/split.ply", {"split.ply:11:", "vertex 1 has too few values"});
    // The fuzzer's input itself, byte for byte.
    const std::string found = std::string("ply\nformat ascii 1.0\ncomment \xdd" "fqzz\nelement vertex 4\nproperty float x\n"
                                          "property float y\nproperty float z\nelement face 8\n"
                                          "property list uchar int vertex_indices\nend_header\n"
                                          "1 0 8\n1 2 0\n1 42949672950 24094967295\n0 1  \r4294967295\n") +
                              "4 0 2 3               \r2\r\r\r\n\r 4 0 2 3    \r\r\r2\n" +
                              "4 0 2 3     \r  \r\r\r\r\r\r\r\r\r\r\r2\n4 1 2 2                \r\r\r\r\r2\n" +
                              "4 0 2 3    \r\r\r2\n4 0 2 3             \r\r\r\r\r2\n4 0 2 3    \r\r\r2\n" +
                              "4 0 2 3           \r\r\r\r\r\r\r\r\r\r\r\r\r\r\r2\n";
    write_file(dir + "/found.ply", found);
    expect_load_error<ParseError>(dir + "/found.ply", {"found.ply:14:", "vertex 3 has too few values"});
}

TEST(IoPlyErrors, EmptyFile) {
    std::string dir = temp_dir("io_ply_empty");
    write_file(dir + "/empty.ply", "");
    expect_load_error<ParseError>(dir + "/empty.ply", {"empty"});
}
TEST(IoPlyErrors, MissingFile) { expect_load_error<IoError>(temp_dir("io_ply_missing") + "/none.ply"); }
TEST(IoPlyErrors, BinaryGarbage) {
    std::string dir = temp_dir("io_ply_garbage");
    write_file(dir + "/garbage.ply", garbage(4096, 2));
    expect_load_error<ParseError>(dir + "/garbage.ply", {"not a PLY file"});
}
TEST(IoPlyErrors, BadFormatLine) {
    std::string dir = temp_dir("io_ply_format");
    write_file(dir + "/f.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
    expect_load_error<ParseError>(dir + "/f.ply", {"f.ply:2:"});
}
TEST(IoPlyErrors, NoFaces) {
    std::string dir = temp_dir("io_ply_no_faces");
    write_file(dir + "/pts.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                 "property float z\nend_header\n0 0 0\n");
    expect_load_error<ParseError>(dir + "/pts.ply", {"no triangles"});
}
TEST(IoPlyErrors, ElementWithoutPropertiesAndHugeCount) {
    // Nothing to read per record, but walking 10^12 of them would never end.
    std::string dir = temp_dir("io_ply_noprops");
    std::string text = ascii_ply_header(3, 1);
    text.insert(text.find("end_header"), "element junk 1000000000000\n");
    write_file(dir + "/np.ply", text + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/np.ply", {"np.ply:", "junk", "no properties"});
}
TEST(IoErrors, NotARegularFile) {
    std::string dir = temp_dir("io_fifo");
    const std::string fifo = dir + "/pipe.obj";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    expect_load_error<IoError>(fifo, {"pipe.obj", "not a regular file"});
}
TEST(IoPlyErrors, ZeroFaces) {
    std::string dir = temp_dir("io_ply_zero_faces");
    write_file(dir + "/zero.ply", ascii_ply_header(3, 0) + "0 0 0\n1 0 0\n0 1 0\n");
    expect_load_error<ParseError>(dir + "/zero.ply", {"no triangles"});
}
TEST(IoPlyErrors, TruncatedBinaryVertices) {
    std::string dir = temp_dir("io_ply_trunc_v");
    std::string full = binary_ply(false);
    write_file(dir + "/trunc.ply", full.substr(0, full.find("end_header\n") + 11 + 20));
    expect_load_error<ParseError>(dir + "/trunc.ply", {"vertex"});
}
TEST(IoPlyErrors, TruncatedBinaryFaces) {
    std::string dir = temp_dir("io_ply_trunc_f");
    std::string full = binary_ply(false);
    write_file(dir + "/trunc.ply", full.substr(0, full.size() - 3));
    expect_load_error<ParseError>(dir + "/trunc.ply", {"truncated", "face"});
}
TEST(IoPlyErrors, GiantDeclaredCount) {
    std::string dir = temp_dir("io_ply_giant");
    std::string s = binary_ply(false);
    s = replace(s, "element vertex 5", "element vertex 99999999999");
    write_file(dir + "/giant.ply", s);
    expect_load_error<ParseError>(dir + "/giant.ply", {"giant.ply:4:", "99999999999"});
}
TEST(IoPlyErrors, NanInBinary) {
    std::string dir = temp_dir("io_ply_nan");
    std::string s = binary_ply(false);
    std::size_t body = s.find("end_header\n") + 11;
    float nan = std::numeric_limits<float>::quiet_NaN();
    std::string bytes;
    put_f32(bytes, nan, false);
    s.replace(body + 13 * 2 + 4, 4, bytes);  // vertex 2's y
    write_file(dir + "/nan.ply", s);
    expect_load_error<ParseError>(dir + "/nan.ply", {"vertex 2", "non-finite"});
}
TEST(IoPlyErrors, InfInAscii) {
    std::string dir = temp_dir("io_ply_inf");
    write_file(dir + "/inf.ply", ascii_ply_header(3, 1) + "0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/inf.ply", {"inf.ply:11:", "non-finite"});
}
TEST(IoPlyErrors, NonNumericAscii) {
    std::string dir = temp_dir("io_ply_word");
    write_file(dir + "/word.ply", ascii_ply_header(3, 1) + "0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/word.ply", {"word.ply:11:", "abc"});
}
TEST(IoPlyErrors, AsciiFewerVerticesThanDeclared) {
    std::string dir = temp_dir("io_ply_short");
    write_file(dir + "/short.ply", ascii_ply_header(4, 1) + "0 0 0\n1 0 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/short.ply");
}
TEST(IoPlyErrors, AsciiEndsBeforeTheDeclaredFaces) {
    std::string dir = temp_dir("io_ply_eof");
    // Long numbers so the size pre-check passes and the body walk finds the end of file.
    write_file(dir + "/eof.ply", ascii_ply_header(3, 1) +
                                     "0.000000 0.000000 0.000000\n1.000000 0.000000 0.000000\n0.000000 1.000000 0.000000\n");
    expect_load_error<ParseError>(dir + "/eof.ply", {"unexpected end of file", "face 0"});
}
TEST(IoPlyErrors, AsciiListLongerThanItsLine) {
    std::string dir = temp_dir("io_ply_list");
    write_file(dir + "/list.ply", ascii_ply_header(3, 2) + "0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/list.ply", {"list.ply:13:"});
}
TEST(IoPlyErrors, SecondFormatLine) {
    // fuzz_ply: an ascii header with a binary format line after it made assimp leak its reader.
    std::string dir = temp_dir("io_ply_two_formats");
    std::string header = ascii_ply_header(3, 1);
    header.insert(header.find("element"), "comment x\nformat binary_big_endian 1.0\n");
    write_file(dir + "/two.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    expect_load_error<ParseError>(dir + "/two.ply", {"two.ply:4:", "a second format line"});
}
TEST(IoPlyErrors, IndexOutOfRangeAscii) {
    std::string dir = temp_dir("io_ply_oor_a");
    write_file(dir + "/oor.ply", ascii_ply_header(3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    expect_load_error<ParseError>(dir + "/oor.ply", {"oor.ply:13:", "out of range"});
}
TEST(IoPlyErrors, IndexOutOfRangeBinary) {
    std::string dir = temp_dir("io_ply_oor_b");
    std::string s = binary_ply(true);
    std::string bytes;
    put_u32(bytes, 5, true);
    s.replace(s.size() - 4, 4, bytes);  // last index of the pentagon
    write_file(dir + "/oor.ply", s);
    expect_load_error<ParseError>(dir + "/oor.ply", {"face 2", "out of range"});
}

// ---------------------------------------------------------------- glTF

/// Buffer: quad positions (48 bytes), 6 ushort indices (12), triangle positions (36).
std::string gltf_buffer(float nan_at_vertex1 = 0, std::uint16_t last_index = 3) {
    std::string b;
    const float quad[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (int i = 0; i < 12; ++i) put_f32(b, i == 3 ? quad[i] + nan_at_vertex1 : quad[i], false);
    for (std::uint16_t i : {0, 1, 2, 0, 2}) put_u16(b, i);
    put_u16(b, last_index);
    const float tri[9] = {0, 0, 1, 1, 0, 1, 0, 1, 1};
    for (float f : tri) put_f32(b, f, false);
    return b;
}

/// A node hierarchy (translated parent, scaled child), a second root with an unindexed
/// triangle, a rotated camera node, one material with a texture; `buffer` is the buffer entry.
std::string gltf_json(const std::string& buffer) {
    return R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0, 2, 3]}, {"nodes": [2]}],
  "nodes": [
    {"children": [1], "translation": [0, 5, 0]},
    {"mesh": 0, "scale": [2, 2, 2]},
    {"mesh": 1},
    {"camera": 0, "translation": [1, 2, 3], "rotation": [0, 0.70710678, 0, 0.70710678]}
  ],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1, "aspectRatio": 1.5}}],
  "meshes": [
    {"name": "quad", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
    {"name": "tri", "primitives": [{"attributes": {"POSITION": 2}}, {"attributes": {"POSITION": 2}, "mode": 1}]}
  ],
  "materials": [{"name": "paint", "emissiveFactor": [1, 0.5, 0],
    "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 0.5], "metallicFactor": 0.3,
                             "roughnessFactor": 0.7, "baseColorTexture": {"index": 0}}}],
  "textures": [{"source": 0}],
  "images": [{"uri": "tex/paint.png"}],
  "buffers": [)" + buffer + R"(],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
    {"buffer": 0, "byteOffset": 48, "byteLength": 12},
    {"buffer": 0, "byteOffset": 60, "byteLength": 36}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
    {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3"}
  ]
})";
}

std::string embedded_gltf(const std::string& buffer_bytes = gltf_buffer()) {
    return gltf_json(R"({"byteLength": 96, "uri": "data:application/octet-stream;base64,)" + base64(buffer_bytes) + "\"}");
}

std::string glb(const std::string& json, const std::string& bin) {
    std::string j = json, b = bin;
    while (j.size() % 4) j += ' ';
    while (b.size() % 4) b += '\0';
    std::string out = "glTF";
    put_u32(out, 2, false);
    put_u32(out, std::uint32_t(12 + 8 + j.size() + 8 + b.size()), false);
    put_u32(out, std::uint32_t(j.size()), false);
    put_u32(out, 0x4E4F534Au, false);
    out += j;
    put_u32(out, std::uint32_t(b.size()), false);
    put_u32(out, 0x004E4942u, false);
    out += b;
    return out;
}

void expect_gltf_scene(const Scene& s, const std::string& dir) {
    std::vector<Triangle> t = s.triangles();
    ASSERT_EQ(t.size(), 3u);  // the LINES primitive adds nothing
    // Quad: scaled by 2, then translated by (0, 5, 0).
    expect_triangle(t[0], {0, 5, 0}, {2, 5, 0}, {2, 7, 0});
    expect_triangle(t[1], {0, 5, 0}, {2, 7, 0}, {0, 7, 0});
    expect_triangle(t[2], {0, 0, 1}, {1, 0, 1}, {0, 1, 1});
    EXPECT_EQ(material_ids_in_order(s), (std::vector<int>{0, 0, -1}));
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    EXPECT_EQ(m.name, "paint");
    EXPECT_FLOAT_EQ(m.diffuse.x, 0.2f);
    EXPECT_FLOAT_EQ(m.diffuse.y, 0.4f);
    EXPECT_FLOAT_EQ(m.diffuse.z, 0.6f);
    EXPECT_FLOAT_EQ(m.dissolve, 0.5f);
    EXPECT_FLOAT_EQ(m.metallic, 0.3f);
    EXPECT_FLOAT_EQ(m.roughness, 0.7f);
    EXPECT_EQ(m.emission, (Vec3{1, 0.5f, 0}));
    EXPECT_EQ(fs::path(m.diffuse_texture), (fs::path(dir) / "tex/paint.png").lexically_normal());
    ASSERT_TRUE(s.camera.has_value());
    const Camera& c = *s.camera;
    EXPECT_EQ(c.eye, (Vec3{1, 2, 3}));
    // -Z turned 90 degrees about +Y looks down -X.
    EXPECT_NEAR(c.target.x, 0.0f, 1e-5);
    EXPECT_NEAR(c.target.y, 2.0f, 1e-5);
    EXPECT_NEAR(c.target.z, 3.0f, 1e-5);
    EXPECT_NEAR(c.up.y, 1.0f, 1e-5);
    EXPECT_NEAR(c.fov_deg, 0.5 * 180.0 / 3.14159265358979, 1e-4);
}

TEST(IoGltf, EmbeddedBufferNodeTransformsAndCamera) {
    std::string dir = temp_dir("io_gltf_embedded");
    write_file(dir + "/s.gltf", embedded_gltf());
    expect_gltf_scene(load_scene(dir + "/s.gltf"), dir);
}
TEST(IoGltf, ExternalBuffer) {
    std::string dir = temp_dir("io_gltf_external");
    write_file(dir + "/data.bin", gltf_buffer());
    write_file(dir + "/s.gltf", gltf_json(R"({"byteLength": 96, "uri": "data.bin"})"));
    expect_gltf_scene(load_scene(dir + "/s.gltf"), dir);
}
TEST(IoGltf, Glb) {
    std::string dir = temp_dir("io_gltf_glb");
    write_file(dir + "/s.glb", glb(gltf_json(R"({"byteLength": 96})"), gltf_buffer()));
    expect_gltf_scene(load_scene(dir + "/s.glb"), dir);
}

TEST(IoGltfErrors, EmptyFile) {
    std::string dir = temp_dir("io_gltf_empty");
    write_file(dir + "/e.gltf", "");
    expect_load_error<ParseError>(dir + "/e.gltf", {"empty"});
}
TEST(IoGltfErrors, GarbageGltf) {
    std::string dir = temp_dir("io_gltf_garbage");
    write_file(dir + "/g.gltf", garbage(2048, 3));
    expect_load_error<ParseError>(dir + "/g.gltf", {"invalid JSON"});
}
TEST(IoGltfErrors, GarbageGlb) {
    std::string dir = temp_dir("io_glb_garbage");
    write_file(dir + "/g.glb", garbage(2048, 4));
    expect_load_error<ParseError>(dir + "/g.glb", {"not a GLB"});
}
TEST(IoGltfErrors, MissingFile) { expect_load_error<IoError>(temp_dir("io_gltf_missing") + "/none.glb"); }
TEST(IoGltfErrors, BadJsonNamesLine) {
    std::string dir = temp_dir("io_gltf_json");
    write_file(dir + "/j.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [,]\n}\n");
    expect_load_error<ParseError>(dir + "/j.gltf", {"j.gltf:3:", "invalid JSON"});
}
TEST(IoGltfErrors, TruncatedGlb) {
    std::string dir = temp_dir("io_glb_trunc");
    std::string g = glb(gltf_json(R"({"byteLength": 96})"), gltf_buffer());
    write_file(dir + "/t.glb", g.substr(0, g.size() - 10));
    expect_load_error<ParseError>(dir + "/t.glb", {"truncated"});
}
TEST(IoGltfErrors, NanPosition) {
    std::string dir = temp_dir("io_gltf_nan");
    write_file(dir + "/nan.gltf", embedded_gltf(gltf_buffer(std::numeric_limits<float>::quiet_NaN())));
    expect_load_error<ParseError>(dir + "/nan.gltf", {"vertex 1", "non-finite"});
}
TEST(IoGltfErrors, IndexOutOfRange) {
    std::string dir = temp_dir("io_gltf_oor");
    write_file(dir + "/oor.gltf", embedded_gltf(gltf_buffer(0, 4)));
    expect_load_error<ParseError>(dir + "/oor.gltf", {"index 4", "out of range"});
}
TEST(IoGltfErrors, IndexCountNotMultipleOfThree) {
    std::string dir = temp_dir("io_gltf_idx3");
    std::string json = replace(embedded_gltf(), R"("count": 6, "type": "SCALAR")", R"("count": 5, "type": "SCALAR")");
    write_file(dir + "/idx.gltf", json);
    expect_load_error<ParseError>(dir + "/idx.gltf", {"idx.gltf", "not a multiple of 3"});
}
TEST(IoGltfErrors, UnsupportedRequiredExtension) {
    std::string dir = temp_dir("io_gltf_ext");
    std::string json = replace(embedded_gltf(), R"("scene": 0,)",
                               R"("scene": 0, "extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"],)");
    write_file(dir + "/ext.gltf", json);
    expect_load_error<ParseError>(dir + "/ext.gltf", {"ext.gltf", "KHR_draco_mesh_compression", "not supported"});
}
TEST(IoGltfErrors, HugeAccessor) {
    std::string dir = temp_dir("io_gltf_huge");
    std::string json = replace(embedded_gltf(), R"("count": 4, "type": "VEC3")", R"("count": 4000000000, "type": "VEC3")");
    write_file(dir + "/huge.gltf", json);
    expect_load_error<ParseError>(dir + "/huge.gltf", {"exceed the bufferView"});
}
TEST(IoGltfErrors, BufferViewBeyondBuffer) {
    std::string dir = temp_dir("io_gltf_bv");
    std::string json = replace(embedded_gltf(), R"("byteOffset": 60, "byteLength": 36)", R"("byteOffset": 60, "byteLength": 3600)");
    write_file(dir + "/bv.gltf", json);
    expect_load_error<ParseError>(dir + "/bv.gltf");
}
TEST(IoGltfErrors, BufferUriEscaping) {
    std::string dir = temp_dir("io_gltf_escape");
    fs::create_directories(dir + "/scene");
    write_file(dir + "/data.bin", gltf_buffer());
    write_file(dir + "/scene/s.gltf", gltf_json(R"({"byteLength": 96, "uri": "../data.bin"})"));
    expect_load_error<ParseError>(dir + "/scene/s.gltf", {"refusing path escaping the scene folder"});
}
TEST(IoGltfErrors, BufferUriFoundOnlyInWorkingDirectoryIsNotUsed) {
    // tinygltf also searches "."; our callbacks must not let it.
    std::string dir = temp_dir("io_gltf_cwd");
    fs::create_directories(dir + "/scene");
    write_file(dir + "/scene/s.gltf", gltf_json(R"({"byteLength": 96, "uri": "cwd_only.bin"})"));
    write_file("cwd_only.bin", gltf_buffer());
    EXPECT_THROW(load_scene(dir + "/scene/s.gltf"), ParseError);
    fs::remove("cwd_only.bin");
}
TEST(IoGltfErrors, ImageUriAbsolute) {
    std::string dir = temp_dir("io_gltf_image");
    write_file(dir + "/s.gltf", replace(embedded_gltf(), "tex/paint.png", "/etc/passwd"));
    expect_load_error<ParseError>(dir + "/s.gltf", {"refusing path escaping the scene folder"});
}
TEST(IoGltfErrors, NodeCycle) {
    std::string dir = temp_dir("io_gltf_cycle");
    std::string json = replace(embedded_gltf(), R"({"mesh": 0, "scale": [2, 2, 2]})", R"({"mesh": 0, "scale": [2, 2, 2], "children": [0]})");
    write_file(dir + "/cycle.gltf", json);
    expect_load_error<ParseError>(dir + "/cycle.gltf", {"cycle"});
}
TEST(IoGltfErrors, SelfCycleAsRoot) {
    std::string dir = temp_dir("io_gltf_self");
    std::string json = replace(embedded_gltf(), R"({"mesh": 1})", R"({"mesh": 1, "children": [2]})");
    write_file(dir + "/self.gltf", json);
    expect_load_error<ParseError>(dir + "/self.gltf", {"node 2"});
}
TEST(IoGltfErrors, DeeplyNestedJson) {
    std::string dir = temp_dir("io_gltf_deep");
    std::string nested(100000, '[');
    nested += std::string(100000, ']');
    write_file(dir + "/deep.gltf", replace(embedded_gltf(), R"("name": "paint",)", R"("name": "paint", "extras": )" + nested + ","));
    expect_load_error<ParseError>(dir + "/deep.gltf", {"nested"});
}
TEST(IoGltfErrors, NoTriangles) {
    std::string dir = temp_dir("io_gltf_no_tris");
    std::string json = replace(embedded_gltf(), R"("scenes": [{"nodes": [0, 2, 3]})", R"("scenes": [{"nodes": [3]})");
    write_file(dir + "/none.gltf", json);
    expect_load_error<ParseError>(dir + "/none.gltf", {"no triangles"});
}

// ---------------------------------------------------------------- dispatch

TEST(IoDispatch, UnknownExtensionListsSupportedOnes) {
    std::string dir = temp_dir("io_unknown_ext");
    write_file(dir + "/model.stl", "solid x\n");
    expect_load_error<ParseError>(dir + "/model.stl", {".obj", ".ply", ".gltf", ".glb"});
}
TEST(IoDispatch, ExtensionIsCaseInsensitive) {
    std::string dir = temp_dir("io_upper_ext");
    write_file(dir + "/A.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ(load_scene(dir + "/A.OBJ").triangle_count(), 1u);
}

// ---------------------------------------------------------------- limits

/// `nodes` nodes that all instance one two-triangle mesh: a few kB that expand to 2 * nodes
/// triangles.
std::string instanced_gltf(int nodes) {
    std::string b;
    const float quad[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (float f : quad) put_f32(b, f, false);
    for (std::uint16_t i : {0, 1, 2, 0, 2, 3}) put_u16(b, i);
    std::string node_list, node_ids;
    for (int n = 0; n < nodes; ++n) {
        node_list += std::string(n ? "," : "") + R"({"mesh": 0, "translation": [)" + std::to_string(n) + ", 0, 0]}";
        if (n) node_ids += ',';
        node_ids += std::to_string(n);  // not `"," + to_string(n)`: gcc 12's false -Wstringop-overflow
    }
    return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [)" + node_ids + R"(]}],
  "nodes": [)" + node_list + R"(],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "buffers": [{"byteLength": 60, "uri": "data:application/octet-stream;base64,)" + base64(b) + R"("}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]})";
}

TEST(IoLimits, DefaultsAreAHundredMillionTrianglesAndThisMachinesMemory) {
    const ImportLimits limits;
    EXPECT_EQ(limits.max_triangles, 100'000'000u);
    EXPECT_EQ(limits.max_memory, ImportLimits::physical_memory());
    EXPECT_GT(limits.max_memory, std::uint64_t(256) << 20);  // any machine that runs this suite has more
}

TEST(IoLimits, MemoryCapRefusesTheSceneBeforeItsTrianglesAreAllocated) {
    const std::string dir = test::temp_dir("io_limits_memory");
    test::write_file(dir + "/many.gltf", instanced_gltf(3000));  // 6000 triangles from a few KB
    test::write_file(dir + "/penta.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nf 1 2 3 4 5\n");
    for (const auto& [name, triangles] : {std::pair{"/many.gltf", 6000u}, std::pair{"/penta.obj", 3u}}) {
        SCOPED_TRACE(name);
        ImportLimits limits;
        limits.max_memory = triangles * ImportLimits::bytes_per_triangle;
        EXPECT_EQ(load_scene(dir + name, limits).triangle_count(), triangles);
        limits.max_memory -= 1;
        try {
            load_scene(dir + name, limits);
            ADD_FAILURE() << "the scene passed a memory cap one byte too small";
        } catch (const ParseError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(name + 1), std::string::npos) << what;
            EXPECT_NE(what.find(std::to_string(triangles) + " triangles need about"), std::string::npos) << what;
            EXPECT_NE(what.find("--max-memory"), std::string::npos) << what;
        }
    }
}

TEST(ByteSize, ParsesUnitsAndRefusesTheRest) {
    EXPECT_EQ(parse_byte_size("4096"), 4096u);
    EXPECT_EQ(parse_byte_size("1K"), 1024u);
    EXPECT_EQ(parse_byte_size("512M"), 512ull << 20);
    EXPECT_EQ(parse_byte_size("8g"), 8ull << 30);
    EXPECT_EQ(parse_byte_size("8GiB"), 8ull << 30);
    EXPECT_EQ(parse_byte_size("8GB"), 8ull << 30);
    EXPECT_EQ(parse_byte_size("1.5G"), 3ull << 29);
    EXPECT_EQ(parse_byte_size("2T"), 2ull << 40);
    EXPECT_EQ(parse_byte_size("100B"), 100u);
    for (const char* bad : {"", "0", "0.1", "G", ".", "1.2.3", "-5", "5X", "5 G", "1e9", "8GiBs", "100BiB", "nan", "99999999T"})
        EXPECT_FALSE(parse_byte_size(bad).has_value()) << bad;
    EXPECT_EQ(format_bytes(12), "12 bytes");
    EXPECT_EQ(format_bytes(1536), "1.5 KiB");
    EXPECT_EQ(format_bytes(double(3ull << 30)), "3.0 GiB");
}

TEST(IoLimits, InstancedGltfIsRefusedBeforeItExpandsPastTheCap) {
    const std::string dir = test::temp_dir("io_limits_gltf");
    test::write_file(dir + "/many.gltf", instanced_gltf(3000));
    EXPECT_EQ(load_scene(dir + "/many.gltf").triangle_count(), 6000u);
    ImportLimits limits;
    limits.max_triangles = 5999;
    try {
        load_scene(dir + "/many.gltf", limits);
        ADD_FAILURE() << "6000 triangles passed a cap of 5999";
    } catch (const ParseError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("many.gltf"), std::string::npos) << what;
        EXPECT_NE(what.find("limit of 5999"), std::string::npos) << what;
    }
    limits.max_triangles = 6000;
    EXPECT_EQ(load_scene(dir + "/many.gltf", limits).triangle_count(), 6000u);
}

TEST(IoLimits, ObjAndPlyCountFanTrianglesAgainstTheCap) {
    const std::string dir = test::temp_dir("io_limits_obj_ply");
    // One pentagon: 3 fan triangles.
    test::write_file(dir + "/penta.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nf 1 2 3 4 5\n");
    test::write_file(dir + "/penta.ply",
                     "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                     "0 0 0\n1 0 0\n1 1 0\n0.5 1.5 0\n0 1 0\n5 0 1 2 3 4\n");
    for (const char* name : {"/penta.obj", "/penta.ply"}) {
        SCOPED_TRACE(name);
        ImportLimits limits;
        limits.max_triangles = 3;
        EXPECT_EQ(load_scene(dir + name, limits).triangle_count(), 3u);
        limits.max_triangles = 2;
        EXPECT_THROW(load_scene(dir + name, limits), ParseError);
    }
}

}  // namespace
}  // namespace boxwood
