// libFuzzer harness: the command-line parser. The input is split at NUL bytes into argv words
// and parsed over every registered subcommand (CLI11 plus boxwood's option checks); commands
// are not run (a render of the built-in scene would take seconds per input). Exit statuses
// other than 0, 1 and 2, and any crash, are findings.
#include <cstdio>
#include <string>
#include <vector>

#include "app.h"
#include "boxwood/core/check.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    std::freopen("/dev/null", "w", stderr);  // each input's one-line error is noise here
    std::freopen("/dev/null", "w", stdout);  // --help output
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
    const int status = boxwood::cli::run_app(int(words.size()), argv.data(), /*parse_only=*/true);
    BOXWOOD_CHECK(status == 0 || status == 1 || status == 2);
    return 0;
}
