// Unit tests for the binary .rays / .hits / .occ files (DESIGN.md s.4).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "boxwood/core/error.h"
#include "boxwood/io/ray_file.h"
#include "test_support.h"

namespace boxwood {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string le_floats(std::initializer_list<float> values) {
    std::string out;
    for (float f : values) {
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        for (int b = 0; b < 4; ++b) out += char((u >> (8 * b)) & 0xFF);
    }
    return out;
}

TEST(RayFile, ReadsHandWrittenLittleEndianRecords) {
    std::string dir = test::temp_dir("ray_file_read");
    std::string path = dir + "/two.rays";
    test::write_file(path, le_floats({1, 2, 3, 0.5f, 0, 0, -1, 100}) + le_floats({-1, 0, 0, 0, 1, 1, 1, infinity}));
    std::vector<Ray> rays = read_rays(path);
    ASSERT_EQ(rays.size(), 2u);
    EXPECT_EQ(rays[0].org, (Vec3{1, 2, 3}));
    EXPECT_EQ(rays[0].tmin, 0.5f);
    EXPECT_EQ(rays[0].dir, (Vec3{0, 0, -1}));
    EXPECT_EQ(rays[0].tmax, 100.0f);
    EXPECT_EQ(rays[1].org, (Vec3{-1, 0, 0}));
    EXPECT_EQ(rays[1].dir, (Vec3{1, 1, 1}));
    EXPECT_EQ(rays[1].tmax, infinity);
}

TEST(RayFile, EmptyFileHasNoRays) {
    std::string path = test::temp_dir("ray_file_empty") + "/empty.rays";
    test::write_file(path, "");
    EXPECT_TRUE(read_rays(path).empty());
}

TEST(RayFile, WriteThenReadRaysRoundTrips) {
    std::string path = test::temp_dir("ray_file_roundtrip") + "/r.rays";
    std::vector<Ray> rays(3);
    for (int i = 0; i < 3; ++i) rays[i] = {{float(i), 1, 2}, 0.25f * i, {0, float(i) + 1, 0}, i == 2 ? infinity : 7.0f};
    write_rays(path, rays);
    EXPECT_EQ(fs::file_size(path), 96u);
    std::vector<Ray> back = read_rays(path);
    ASSERT_EQ(back.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(back[i].org, rays[i].org);
        EXPECT_EQ(back[i].tmin, rays[i].tmin);
        EXPECT_EQ(back[i].dir, rays[i].dir);
        EXPECT_EQ(back[i].tmax, rays[i].tmax);
    }
}

TEST(RayFile, SizeNotMultipleOf32IsParseError) {
    std::string path = test::temp_dir("ray_file_bad_size") + "/bad.rays";
    test::write_file(path, std::string(33, '\0'));
    try {
        read_rays(path);
        FAIL() << "expected ParseError";
    } catch (const ParseError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_NE(what.find("size 33 is not a multiple of 32 bytes"), std::string::npos) << what;
    }
}

TEST(RayFile, MissingFileAndDirectoryAreIoErrors) {
    std::string dir = test::temp_dir("ray_file_missing");
    EXPECT_THROW(read_rays(dir + "/nope.rays"), IoError);
    EXPECT_THROW(read_rays(dir), IoError);
    try {
        read_rays(dir + "/nope.rays");
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("nope.rays"), std::string::npos);
    }
}

TEST(RayFile, HitsHaveTheExact16ByteLayout) {
    std::string path = test::temp_dir("ray_file_hits") + "/h.hits";
    std::vector<Hit> hits{{2.5f, 7u, 0.25f, 0.5f}, Hit{}};
    write_hits(path, hits);
    std::string bytes = slurp(path);
    ASSERT_EQ(bytes.size(), 32u);
    EXPECT_EQ(bytes.substr(0, 4), le_floats({2.5f}));
    EXPECT_EQ(bytes.substr(4, 4), std::string("\x07\x00\x00\x00", 4));
    EXPECT_EQ(bytes.substr(8, 8), le_floats({0.25f, 0.5f}));
    EXPECT_EQ(bytes.substr(16, 4), le_floats({infinity}));  // miss: t = +inf
    EXPECT_EQ(bytes.substr(20, 4), std::string("\xFF\xFF\xFF\xFF", 4));  // prim 0xFFFFFFFF
    std::vector<Hit> back = read_hits(path);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back[0].prim, 7u);
    EXPECT_EQ(back[0].t, 2.5f);
    EXPECT_FALSE(back[1].is_hit());
}

TEST(RayFile, HitsSizeNotMultipleOf16IsParseError) {
    std::string path = test::temp_dir("ray_file_hits_bad") + "/h.hits";
    test::write_file(path, std::string(20, '\0'));
    EXPECT_THROW(read_hits(path), ParseError);
}

TEST(RayFile, OcclusionIsOneBytePerRayZeroOrOne) {
    std::string path = test::temp_dir("ray_file_occ") + "/o.occ";
    std::vector<std::uint8_t> occ{1, 0, 0, 1, 5};
    write_occlusion(path, occ);
    EXPECT_EQ(slurp(path), std::string("\x01\x00\x00\x01\x01", 5));
}

TEST(RayFile, AtomicWriteReplacesAndLeavesNoTemporary) {
    std::string dir = test::temp_dir("ray_file_atomic");
    std::string path = dir + "/o.occ";
    test::write_file(path, "old content that is longer");
    write_occlusion(path, std::vector<std::uint8_t>{0, 1});
    EXPECT_EQ(slurp(path), std::string("\x00\x01", 2));
    int entries = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        ++entries;
        EXPECT_EQ(entry.path().filename(), "o.occ");
    }
    EXPECT_EQ(entries, 1);
}

TEST(RayFile, WriteIntoMissingFolderIsIoErrorAndLeavesNothing) {
    std::string dir = test::temp_dir("ray_file_write_fail");
    EXPECT_THROW(write_hits(dir + "/no/such/folder/h.hits", std::vector<Hit>(2)), IoError);
    // Target is a directory: the temporary is written, the rename fails, the temporary is removed.
    fs::create_directories(dir + "/target.hits/child");
    EXPECT_THROW(write_hits(dir + "/target.hits", std::vector<Hit>(2)), IoError);
    for (const auto& entry : fs::directory_iterator(dir))
        EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace boxwood
