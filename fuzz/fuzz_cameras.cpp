// libFuzzer harness: a cameras.json file (the camera list `render` and `bench` read) through
// find_listed_camera, for a scene named in it.
#include "boxwood/core/error.h"
#include "fuzz_support.h"
#include "boxwood/io/camera_list.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace boxwood;
    const std::string cameras = fuzz::write_input("cameras.json", data, size);
    static const std::string scene = [] {
        const std::uint8_t tri[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        return fuzz::write_input("scene.obj", tri, sizeof tri - 1);
    }();
    try {
        (void)find_listed_camera(scene, cameras);
    } catch (const Error&) {
        // Malformed JSON or values are reported as an Error: the expected outcome.
    }
    return 0;
}
