// libFuzzer harness: the command-line parser. The input is split at NUL bytes into argv words
// and parsed over every registered subcommand (CLI11 plus boxwood's option checks); commands
// are not run (a render of the built-in scene would take seconds per input). Exit statuses
// other than 0, 1 and 2, and any crash, are findings.
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "app.h"
#include "boxwood/core/check.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // Each input's one-line error and --help text are noise here. Only the C++ streams are
    // silenced: libFuzzer reports through the C stderr, which must stay.
    static std::ostringstream sink;
    std::cerr.rdbuf(sink.rdbuf());
    std::cout.rdbuf(sink.rdbuf());
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<std::string> words{"boxwood"};
    std::string word;
    for (std::size_t i = 0; i < size && words.size() < 64; ++i) {
        if (data[i] == 0) {
            words.push_back(word);
            word.clear();
        } else {
            word += char(data[i]);
        }
    }
    if (!word.empty()) words.push_back(word);
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    if (auto* buf = dynamic_cast<std::stringbuf*>(std::cerr.rdbuf())) buf->str({});  // keep memory flat
    const int status = boxwood::cli::run_app(int(words.size()), argv.data(), /*parse_only=*/true);
    BOXWOOD_CHECK(status == 0 || status == 1 || status == 2);
    return 0;
}
