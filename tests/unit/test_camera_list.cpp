// cameras.json lists: the shared scenes' list, lookup beside and above the scene, and every way
// an entry can be wrong (one ParseError naming the list and the entry).
#include <gtest/gtest.h>

#include <filesystem>

#include "boxwood/core/error.h"
#include "boxwood/io/camera_list.h"
#include "test_support.h"

namespace boxwood {
namespace {

TEST(CameraList, FindsTheSharedBunnyCamera) {
    const auto listed = find_listed_camera(test::scene_path("stanford_bunny.obj"));
    ASSERT_TRUE(listed.has_value());
    EXPECT_EQ(std::filesystem::path(listed->list).filename(), "cameras.json");
    EXPECT_FLOAT_EQ(listed->camera.fov_deg, 40.0f);
    EXPECT_NEAR(listed->camera.eye.z, 0.26f, 1e-6f);
}

TEST(CameraList, ParentFolderListAndMissingEntry) {
    const std::string dir = test::temp_dir("camera_list_parent");
    std::filesystem::create_directories(dir + "/sub");
    test::write_file(dir + "/sub/a.obj", "v 0 0 0\n");
    test::write_file(dir + "/cameras.json",
                     R"({"a": {"file": "sub/a.obj", "eye": [0, 0, 5], "target": [0, 0, 0]}, "b": {"file": 3}})");
    const auto listed = find_listed_camera(dir + "/sub/a.obj");
    ASSERT_TRUE(listed.has_value());
    EXPECT_EQ(listed->key, "a");
    EXPECT_EQ(listed->camera.up, (Vec3{0, 1, 0}));
    EXPECT_FLOAT_EQ(listed->camera.fov_deg, 40.0f);
    test::write_file(dir + "/sub/other.obj", "v 0 0 0\n");
    EXPECT_FALSE(find_listed_camera(dir + "/sub/other.obj").has_value());
    EXPECT_THROW(find_listed_camera(dir + "/sub/a.obj", dir + "/missing.json"), IoError);
}

TEST(CameraList, BadEntriesAreOneParseErrorNamingTheEntry) {
    const std::string dir = test::temp_dir("camera_list_bad");
    test::write_file(dir + "/a.obj", "v 0 0 0\n");
    const char* bad[] = {
        R"({"k": {"file": "a.obj", "eye": [0, 0], "target": [0, 0, 0]}})",
        R"({"k": {"file": "a.obj", "eye": [0, 0, "x"], "target": [0, 0, 0]}})",
        R"({"k": {"file": "a.obj", "eye": [0, 0, 1e300], "target": [0, 0, 0]}})",
        R"({"k": {"file": "a.obj", "eye": [0, 0, 1], "target": [0, 0, 1]}})",
        R"({"k": {"file": "a.obj", "eye": [0, 0, 1], "target": [0, 0, 0], "up": [0, 0, 0]}})",
        R"({"k": {"file": "a.obj", "eye": [0, 0, 1], "target": [0, 0, 0], "fov_deg": 180}})",
        R"({"k": {"file": "a.obj", "eye": [0, 0, 1], "target": [0, 0, 0], "fov_deg": "wide"}})",
        R"({"k": {"file": "a.obj", "target": [0, 0, 0]}})",
    };
    for (const char* text : bad) {
        SCOPED_TRACE(text);
        test::write_file(dir + "/cameras.json", text);
        try {
            find_listed_camera(dir + "/a.obj");
            ADD_FAILURE() << "accepted";
        } catch (const ParseError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("cameras.json: entry 'k'"), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << what;
        }
    }
    for (const char* text : {"[1, 2]", "{", "\x01\x02"}) {
        test::write_file(dir + "/cameras.json", text);
        EXPECT_THROW(find_listed_camera(dir + "/a.obj"), ParseError) << text;
    }
}

}  // namespace
}  // namespace boxwood
