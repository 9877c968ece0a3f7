#include "test_support.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

namespace boxwood::test {

std::string scene_path(const std::string& name) { return std::string(BOXWOOD_SCENES_DIR) + "/" + name; }

std::string temp_dir(const std::string& test_name) {
    std::filesystem::path dir = std::filesystem::path(BOXWOOD_TEST_TMP) / test_name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

void write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out.write(text.data(), std::streamsize(text.size()));
}

static std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

CliResult run_cli(const std::string& args) {
    static int counter = 0;
    std::string dir = temp_dir("cli_capture_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
    std::string out_path = dir + "/stdout", err_path = dir + "/stderr";
    std::string command = std::string("'") + BOXWOOD_CLI + "' " + args + " >'" + out_path + "' 2>'" +
                          err_path + "' </dev/null";
    int raw = std::system(command.c_str());
    CliResult result;
    result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    result.out = slurp(out_path);
    result.err = slurp(err_path);
    return result;
}

}  // namespace boxwood::test
