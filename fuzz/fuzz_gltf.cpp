// libFuzzer harness: GLTF files through load_scene (our validation and the library behind
// it), then the BVH.
#include "boxwood/core/error.h"
#include "boxwood/io/import.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace boxwood;
    const std::string path = fuzz::write_input("fuzz.gltf", data, size);
    try {
        fuzz::trace_small_scene(load_scene(path));
    } catch (const Error&) {
        // Bad input is reported as an Error: that is the expected outcome, not a finding.
    }
    return 0;
}
