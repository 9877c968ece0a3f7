// Every bad scene input of the foundation issue (section 2) through `boxwood stats FILE --json`:
// exit status 1, nothing on stdout, one line on stderr naming the file. The importer's wording
// is its own: only the file name (and line number where one is known) are asserted.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace boxwood::test {
namespace {

/// Runs `stats FILE --json` and checks the failure contract. Returns stderr for further checks.
std::string expect_bad_scene(const std::string& path, const std::string& must_name) {
    const CliResult r = run_cli("stats " + quoted(path) + " --json");
    EXPECT_EQ(r.status, 1) << path << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << path << ": stdout must stay empty on failure\n" << r.out;
    EXPECT_TRUE(is_one_line(r.err)) << path << ": stderr must be one line\n[" << r.err << "]";
    EXPECT_NE(r.err.find(must_name), std::string::npos) << "message must name " << must_name << "\n" << r.err;
    return r.err;
}

/// Writes `text` to DIR/name and returns the path.
std::string scene_file(const std::string& dir, const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    write_file(path, text);
    return path;
}

std::string garbage(std::size_t size, unsigned seed) {
    std::mt19937 rng(seed);
    std::string bytes(size, '\0');
    for (char& c : bytes) c = char(rng() & 0xFF);
    return bytes;
}

std::string le_floats(std::initializer_list<float> values) {
    std::string out;
    for (float v : values) out.append(reinterpret_cast<const char*>(&v), 4);
    return out;
}

std::string binary_ply_header(int vertices, int faces) {
    return "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
           std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string binary_ply_face(std::int32_t a, std::int32_t b, std::int32_t c) {
    std::string out(1, char(3));
    for (std::int32_t i : {a, b, c}) out.append(reinterpret_cast<const char*>(&i), 4);
    return out;
}

std::string ascii_ply(const std::string& vertex_lines, const std::string& face_lines, int vertices, int faces) {
    return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
           "\nproperty list uchar int vertex_indices\nend_header\n" + vertex_lines + face_lines;
}

const std::string triangle_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

TEST(CliBadInput, MissingFile) {
    const std::string dir = temp_dir("bad_missing");
    for (const char* name : {"absent.obj", "absent.ply", "absent.glb", "absent.gltf"})
        expect_bad_scene(dir + "/" + name, dir + "/" + name);
}

TEST(CliBadInput, DirectoryInsteadOfFile) {
    const std::string dir = temp_dir("bad_directory");
    std::filesystem::create_directories(dir + "/folder.obj");
    expect_bad_scene(dir + "/folder.obj", "folder.obj");
}

TEST(CliBadInput, EmptyFiles) {
    const std::string dir = temp_dir("bad_empty");
    for (const char* name : {"empty.obj", "empty.ply", "empty.glb", "empty.gltf"})
        expect_bad_scene(scene_file(dir, name, ""), name);
}

TEST(CliBadInput, TruncatedBinaryPly) {
    const std::string dir = temp_dir("bad_truncated_ply");
    const std::string vertices = le_floats({0, 0, 0, 1, 0, 0, 0, 1, 0});
    // The intact file loads (so the failures below are about the truncation).
    const std::string whole = binary_ply_header(3, 1) + vertices + binary_ply_face(0, 1, 2);
    const CliResult ok = run_cli("stats " + quoted(scene_file(dir, "whole.ply", whole)) + " --json");
    ASSERT_EQ(ok.status, 0) << ok.err;
    EXPECT_EQ(nlohmann::json::parse(ok.out).at("triangles"), 1);

    expect_bad_scene(scene_file(dir, "cut_in_faces.ply", whole.substr(0, whole.size() - 5)), "cut_in_faces.ply");
    expect_bad_scene(scene_file(dir, "cut_in_vertices.ply", binary_ply_header(3, 1) + vertices.substr(0, 20)),
                     "cut_in_vertices.ply");
    expect_bad_scene(scene_file(dir, "header_only.ply", binary_ply_header(3, 1)), "header_only.ply");
    expect_bad_scene(scene_file(dir, "cut_in_header.ply", binary_ply_header(3, 1).substr(0, 40)),
                     "cut_in_header.ply");
}

TEST(CliBadInput, BinaryGarbage) {
    const std::string dir = temp_dir("bad_garbage");
    unsigned seed = 1;
    for (const char* name : {"garbage.obj", "garbage.ply", "garbage.glb", "garbage.gltf"})
        expect_bad_scene(scene_file(dir, name, garbage(4096, seed++)), name);
    // Right magic, garbage after it.
    expect_bad_scene(scene_file(dir, "magic.ply", "ply\n" + garbage(4096, 7)), "magic.ply");
    expect_bad_scene(scene_file(dir, "magic.glb", "glTF" + garbage(4096, 8)), "magic.glb");
    expect_bad_scene(scene_file(dir, "broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [{"),
                     "broken.gltf");
}

TEST(CliBadInput, MalformedObjLineNamesTheLine) {
    const std::string dir = temp_dir("bad_obj_line");
    // Line 13 holds a vertex with a non-number coordinate.
    std::string text;
    for (int i = 1; i <= 8; ++i) text += "# comment line " + std::string(i % 2 ? "a" : "b") + "\n";
    text += "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 1.0 abc 0.0\nf 1 2 3\n";
    std::string err = expect_bad_scene(scene_file(dir, "bad_vertex.obj", text), "bad_vertex.obj");
    EXPECT_TRUE(contains_number(err, 13)) << "expected line 13 in: " << err;

    // Line 5 holds a face with a non-number index.
    err = expect_bad_scene(scene_file(dir, "bad_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 x\n"), "bad_face.obj");
    EXPECT_TRUE(contains_number(err, 5)) << "expected line 5 in: " << err;
}

TEST(CliBadInput, NonFiniteCoordinates) {
    const std::string dir = temp_dir("bad_nonfinite");
    expect_bad_scene(scene_file(dir, "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "nan.obj");
    expect_bad_scene(scene_file(dir, "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"), "inf.obj");
    expect_bad_scene(scene_file(dir, "overflow.obj", "v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n"), "overflow.obj");
    expect_bad_scene(scene_file(dir, "nan.ply", ascii_ply("0 0 0\n1 nan 0\n0 1 0\n", "3 0 1 2\n", 3, 1)), "nan.ply");
    const float nan = std::numeric_limits<float>::quiet_NaN();
    expect_bad_scene(scene_file(dir, "nan_binary.ply",
                                binary_ply_header(3, 1) + le_floats({0, 0, 0, 1, 0, 0, 0, nan, 0}) +
                                    binary_ply_face(0, 1, 2)),
                     "nan_binary.ply");
}

TEST(CliBadInput, FaceIndexOutOfRange) {
    const std::string dir = temp_dir("bad_index");
    expect_bad_scene(scene_file(dir, "past_end.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), "past_end.obj");
    expect_bad_scene(scene_file(dir, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), "zero.obj");
    expect_bad_scene(scene_file(dir, "relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"), "relative.obj");
    expect_bad_scene(scene_file(dir, "past_end.ply", ascii_ply("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 3\n", 3, 1)),
                     "past_end.ply");
    expect_bad_scene(scene_file(dir, "negative.ply", binary_ply_header(3, 1) + le_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) +
                                                         binary_ply_face(0, -1, 2)),
                     "negative.ply");
}

/// An OBJ in DIR/sub whose `mtllib` names DIR/outside.mtl (as ../outside.mtl or as an absolute
/// path). The file exists, so only the escape itself can be the reason for refusing it.
void expect_refused_mtllib(const std::string& test, bool absolute) {
    const std::string dir = temp_dir(test);
    std::filesystem::create_directories(dir + "/sub");
    write_file(dir + "/outside.mtl", "newmtl m\nKd 1 0 0\n");
    const std::string reference = absolute ? dir + "/outside.mtl" : "../outside.mtl";
    const std::string obj = scene_file(dir + "/sub", "scene.obj", "mtllib " + reference + "\nusemtl m\n" + triangle_obj);
    const CliResult r = run_cli("stats " + quoted(obj) + " --json");
    EXPECT_EQ(r.status, 1) << reference << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(is_one_line(r.err)) << "[" << r.err << "]";
    EXPECT_TRUE(r.err.find("scene.obj") != std::string::npos || r.err.find("outside.mtl") != std::string::npos)
        << r.err;
}

TEST(CliBadInput, MtllibEscapingTheFolderIsRefused) { expect_refused_mtllib("bad_mtllib_relative", false); }

TEST(CliBadInput, MtllibAbsolutePathIsRefused) { expect_refused_mtllib("bad_mtllib_absolute", true); }

TEST(CliBadInput, MtlTextureEscapingTheFolderIsRefused) {
    const std::string dir = temp_dir("bad_map_kd");
    std::filesystem::create_directories(dir + "/sub");
    write_file(dir + "/texture.png", garbage(64, 3));
    for (const std::string& texture : {std::string("../texture.png"), dir + "/texture.png"}) {
        write_file(dir + "/sub/scene.mtl", "newmtl m\nKd 1 1 1\nmap_Kd " + texture + "\n");
        const std::string obj = scene_file(dir + "/sub", "scene.obj", "mtllib scene.mtl\nusemtl m\n" + triangle_obj);
        const CliResult r = run_cli("stats " + quoted(obj) + " --json");
        EXPECT_EQ(r.status, 1) << texture << "\n" << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
        EXPECT_TRUE(is_one_line(r.err)) << "[" << r.err << "]";
        EXPECT_TRUE(r.err.find("scene.mtl") != std::string::npos || r.err.find("scene.obj") != std::string::npos ||
                    r.err.find("texture.png") != std::string::npos)
            << r.err;
    }
}

TEST(CliBadInput, MaterialsInsideTheFolderAreFine) {
    // The contrast case: the same files, all inside the scene's folder, load.
    const std::string dir = temp_dir("good_mtl");
    write_file(dir + "/scene.mtl", "newmtl m\nKd 1 1 1\n");
    const std::string obj = scene_file(dir, "scene.obj", "mtllib scene.mtl\nusemtl m\n" + triangle_obj);
    const CliResult r = run_cli("stats " + quoted(obj) + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out).at("triangles"), 1);
}

TEST(CliBadInput, DegenerateTriangleIsCountedNotAnError) {
    const std::string dir = temp_dir("degenerate");
    // Triangle 2 repeats a vertex, triangle 3 is collinear: zero area, kept out and counted.
    const std::string obj = scene_file(dir, "degenerate.obj",
                                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
                                       "f 1 2 3\nf 1 1 2\nf 1 2 4\n");
    for (const char* accel : {"bvh", "brute"}) {
        const CliResult r = run_cli("stats " + quoted(obj) + " --json --accel " + accel);
        ASSERT_EQ(r.status, 0) << r.err;
        const nlohmann::json j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j.at("triangles"), 3);
        EXPECT_EQ(j.at("degenerate"), 2);
    }
}

/// Every subcommand that reads a scene, on `scene`, with its outputs and a one-ray rays file in `dir`.
std::vector<std::string> scene_commands(const std::string& scene, const std::string& dir) {
    write_rays_file(dir + "/one.rays", {Ray{{0, 0, 1}, 0, {0, 0, -1}, infinity}});
    return {"stats " + scene, "render " + scene + " -o " + quoted(dir + "/x.png") + " --width 8 --height 8",
            "raycast " + scene + " --rays " + quoted(dir + "/one.rays") + " --out " + quoted(dir + "/x.hits"),
            "bench " + scene + " --build-only"};
}

TEST(CliBadInput, TriangleCapRefusesTheSceneInEveryCommand) {
    const std::string bunny = quoted(scene_path("stanford_bunny.obj"));
    for (const std::string& args : scene_commands(bunny, temp_dir("cli_triangle_cap"))) {
        SCOPED_TRACE(args);
        const CliResult r = run_cli(args + " --max-triangles 69450");
        EXPECT_EQ(r.status, 1) << r.err;
        EXPECT_TRUE(is_one_line(r.err)) << r.err;
        EXPECT_NE(r.err.find("69451 triangles is more than the limit of 69450"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("stanford_bunny.obj"), std::string::npos) << r.err;
        EXPECT_EQ(run_cli(args + " --max-triangles 0").status, 2);
    }
    EXPECT_EQ(run_cli("stats " + bunny + " --max-triangles 69451").status, 0);
}

TEST(CliBadInput, MemoryCapRefusesScenesRaysAndImagesThatWouldNotFit) {
    const std::string bunny = quoted(scene_path("stanford_bunny.obj"));
    const std::string dir = temp_dir("cli_memory_cap");
    // The bunny's 69451 triangles need about 19.9 MiB at 300 bytes each.
    for (const std::string& args : scene_commands(bunny, dir)) {
        SCOPED_TRACE(args);
        const CliResult r = run_cli(args + " --max-memory 16M");
        EXPECT_EQ(r.status, 1) << r.err;
        EXPECT_TRUE(is_one_line(r.err)) << r.err;
        EXPECT_NE(r.err.find("stanford_bunny.obj"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("69451 triangles need about 19.9 MiB"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("memory limit of 16.0 MiB (raise it with --max-memory)"), std::string::npos) << r.err;
        for (const char* bad : {"0", "12Q", "G", "-5", "1.5.2"}) {
            const CliResult b = run_cli(args + " --max-memory " + bad);
            EXPECT_EQ(b.status, 2) << bad << "\n" << b.err;
            EXPECT_NE(b.err.find("--max-memory " + std::string(bad)), std::string::npos) << b.err;
        }
    }
    EXPECT_EQ(run_cli("stats " + bunny + " --max-memory 20M").status, 0);

    // A rays file that fits with the scene in 21 MiB only when it is small.
    std::vector<Ray> many(40000, Ray{{0, 0, 1}, 0, {0, 0, -1}, infinity});
    write_rays_file(dir + "/many.rays", many);
    const std::string raycast = "raycast " + bunny + " --out " + quoted(dir + "/many.hits") + " --max-memory 21M --rays ";
    const CliResult r = run_cli(raycast + quoted(dir + "/many.rays"));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("many.rays: 40000 rays with their hits and the scene need about"), std::string::npos)
        << r.err;
    EXPECT_EQ(run_cli(raycast + quoted(dir + "/one.rays")).status, 0);

    // Images and bench workloads are sized before anything is allocated: bad usage, status 2.
    const CliResult image = run_cli("render -o " + quoted(dir + "/big.png") + " --width 4096 --height 4096 --max-memory 100M");
    EXPECT_EQ(image.status, 2) << image.err;
    EXPECT_NE(image.err.find("the image needs 512.0 MiB, more than half of the memory limit of 100.0 MiB"),
              std::string::npos)
        << image.err;
    const CliResult wide = run_cli("render -o " + quoted(dir + "/wide.png") + " --width 2000000 --height 1");
    EXPECT_EQ(wide.status, 2) << wide.err;
    EXPECT_NE(wide.err.find("--width 2000000 --height 1: at most 1048576 pixels a side"), std::string::npos)
        << wide.err;
    const CliResult bench = run_cli("bench --width 16384 --height 16384 --max-memory 1G");
    EXPECT_EQ(bench.status, 2) << bench.err;
    EXPECT_NE(bench.err.find("--width 16384 --height 16384: the rays need about"), std::string::npos) << bench.err;
    // A rays file for bench is sized before it is read (its rays with two hits each: 2.4 MiB).
    const CliResult file = run_cli("bench --rays " + quoted(dir + "/many.rays") + " --max-memory 2M");
    EXPECT_EQ(file.status, 1) << file.err;
    EXPECT_NE(file.err.find("many.rays: 40000 rays with their hits need about 2.4 MiB"), std::string::npos)
        << file.err;
}

}  // namespace
}  // namespace boxwood::test
