// libFuzzer harness: OBJ (+MTL) through load_scene, then the BVH. An input may carry an MTL
// file after a line "#--mtl--"; it is written as fuzz.mtl beside fuzz.obj (which can name it
// with `mtllib fuzz.mtl`).
#include <string_view>

#include "boxwood/core/error.h"
#include "boxwood/io/import.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace boxwood;
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    const std::string_view marker = "\n#--mtl--\n";
    const std::size_t split = all.find(marker);
    const std::string_view obj = all.substr(0, split);
    const std::string_view mtl = split == std::string_view::npos ? std::string_view{} : all.substr(split + marker.size());
    fuzz::write_input("fuzz.mtl", reinterpret_cast<const std::uint8_t*>(mtl.data()), mtl.size());
    const std::string path = fuzz::write_input("fuzz.obj", reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size());
    try {
        fuzz::trace_small_scene(load_scene(path));
    } catch (const Error&) {
        // Bad input is reported as an Error: that is the expected outcome, not a finding.
    }
    return 0;
}
