/// \file import.cpp
/// load_scene: dispatch by extension, plus the helpers shared by every importer.
#include "boxwood/io/import.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <system_error>
#include <unistd.h>

#include "boxwood/core/byte_size.h"
#include "io_util.h"

namespace boxwood {
namespace io_detail {

namespace fs = std::filesystem;

std::string read_whole_file(const std::string& path) {
    std::error_code ec;
    fs::file_status status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw IoError(path + ": no such file");
    if (fs::is_directory(status)) throw IoError(path + ": is a directory, not a file");
    // FIFOs, devices and sockets could block forever or never end: only regular files.
    if (!fs::is_regular_file(status)) throw IoError(path + ": not a regular file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open for reading");
    std::string data;
    in.seekg(0, std::ios::end);
    std::streamoff size = in.tellg();
    if (size < 0) throw IoError(path + ": cannot determine the file size");
    in.seekg(0, std::ios::beg);
    data.resize(std::size_t(size));
    in.read(data.data(), size);
    if (in.gcount() != size) throw IoError(path + ": read failed");
    return data;
}

std::string one_line(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) out += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
    std::size_t b = out.find_first_not_of(' '), e = out.find_last_not_of(' ');
    if (b == std::string::npos) return {};
    out = out.substr(b, e - b + 1);
    // Collapse runs of spaces left by joined lines.
    std::string compact;
    for (char c : out)
        if (!(c == ' ' && !compact.empty() && compact.back() == ' ')) compact += c;
    return compact;
}

void parse_error(const std::string& file, std::size_t line, const std::string& what) {
    std::string message = file;
    if (line > 0) {
        message += ':';
        message += std::to_string(line);
    }
    message += ": ";
    message += one_line(what);
    throw ParseError(message);
}

NumberStatus parse_real(std::string_view token, double& out) {
    if (token.empty()) return NumberStatus::bad;
    // from_chars rejects a leading '+', which OBJ/PLY writers do emit.
    if (token[0] == '+' && token.size() > 1 && token[1] != '-' && token[1] != '+') token.remove_prefix(1);
    const char* end = token.data() + token.size();
    auto [ptr, ec] = std::from_chars(token.data(), end, out);
    if (ptr != end) return NumberStatus::bad;
    if (ec == std::errc::result_out_of_range) {
        // Overflow (1e999) or underflow (1e-999): strtod tells which.
        std::string copy(token);
        errno = 0;
        double v = std::strtod(copy.c_str(), nullptr);
        if (std::isinf(v)) return NumberStatus::non_finite;
        out = v;
        return NumberStatus::ok;
    }
    if (ec != std::errc()) return NumberStatus::bad;
    if (!std::isfinite(out) || std::fabs(out) > double(FLT_MAX)) return NumberStatus::non_finite;
    return NumberStatus::ok;
}

bool parse_integer(std::string_view token, long long& out) {
    if (token.empty()) return false;
    if (token[0] == '+' && token.size() > 1 && token[1] != '-' && token[1] != '+') token.remove_prefix(1);
    const char* end = token.data() + token.size();
    auto [ptr, ec] = std::from_chars(token.data(), end, out);
    return ec == std::errc() && ptr == end;
}

fs::path folder_of(const std::string& path) {
    fs::path parent = fs::path(path).parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

static bool is_within(const fs::path& base, const fs::path& candidate) {
    auto b = base.begin(), c = candidate.begin();
    for (; b != base.end(); ++b, ++c) {
        if (b->empty()) continue;  // trailing separator
        if (c == candidate.end() || *b != *c) return false;
    }
    return true;
}

fs::path resolve_inside(const fs::path& scene_dir, const fs::path& base_dir, const std::string& reference,
                        const std::string& file, std::size_t line) {
    const std::string what = "refusing path escaping the scene folder: " + reference;
    fs::path ref(reference);
    if (reference.empty()) parse_error(file, line, "empty file reference");
    if (ref.is_absolute() || ref.has_root_name() || ref.has_root_directory()) parse_error(file, line, what);
    std::error_code ec;
    fs::path root = fs::weakly_canonical(fs::absolute(scene_dir, ec), ec);
    if (ec) parse_error(file, line, "cannot resolve the scene folder");
    fs::path joined = base_dir / ref;
    // weakly_canonical follows symlinks for the part that exists, so a link pointing out is caught.
    fs::path target = fs::weakly_canonical(fs::absolute(joined, ec), ec);
    if (ec || !is_within(root, target)) parse_error(file, line, what);
    return joined.lexically_normal();
}

void warn(const std::string& file, const std::string& what) {
    std::cerr << "boxwood: warning: " << file << ": " << one_line(what) << "\n";
}

void check_triangle_budget(const std::string& file, std::uint64_t triangles, const ImportLimits& limits) {
    if (triangles > limits.max_triangles)
        parse_error(file, std::to_string(triangles) + " triangles is more than the limit of " +
                              std::to_string(limits.max_triangles) + " (raise it with --max-triangles)");
    if (triangles > limits.max_memory / ImportLimits::bytes_per_triangle) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "%llu triangles need about %s (%llu bytes each for the scene, the BVH and its build), "
                      "more than the memory limit of %s (raise it with --max-memory)",
                      static_cast<unsigned long long>(triangles),
                      format_bytes(double(triangles) * double(ImportLimits::bytes_per_triangle)).c_str(),
                      static_cast<unsigned long long>(ImportLimits::bytes_per_triangle),
                      format_bytes(double(limits.max_memory)).c_str());
        parse_error(file, buf);
    }
}

}  // namespace io_detail

std::uint64_t ImportLimits::physical_memory() { return physical_memory_bytes(); }

Scene load_scene(const std::string& path, const ImportLimits& limits) {
    std::error_code ec;
    auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) throw IoError(path + ": no such file");
    if (std::filesystem::is_directory(status)) throw IoError(path + ": is a directory, not a file");

    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    Scene scene;
    if (ext == ".obj")
        scene = io_detail::load_obj(path, limits);
    else if (ext == ".ply")
        scene = io_detail::load_ply(path, limits);
    else if (ext == ".gltf")
        scene = io_detail::load_gltf(path, false, limits);
    else if (ext == ".glb")
        scene = io_detail::load_gltf(path, true, limits);
    else
        io_detail::parse_error(path, "unknown scene format '" + ext +
                                         "' (supported: .obj, .ply, .gltf, .glb)");
    if (scene.triangle_count() == 0) io_detail::parse_error(path, "no triangles");
    scene.source = path;
    return scene;
}

}  // namespace boxwood
