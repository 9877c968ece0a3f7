#pragma once
/// \file io_util.h
/// Private helpers shared by the importers: whole-file reads, one-line error messages,
/// number parsing that rejects what the libraries would silently turn into 0, and the
/// "stay inside the scene folder" check for referenced files.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "boxwood/core/error.h"
#include "boxwood/geometry/scene.h"
#include "boxwood/io/import.h"

namespace boxwood::io_detail {

/// Reads a whole file. Throws IoError naming `path` if it is missing, a directory or unreadable.
std::string read_whole_file(const std::string& path);

/// Collapses a library's (possibly multi-line) message into one trimmed line.
std::string one_line(std::string_view text);

/// Throws ParseError "FILE:LINE: what" (line > 0) or "FILE: what" (line == 0).
[[noreturn]] void parse_error(const std::string& file, std::size_t line, const std::string& what);
[[noreturn]] inline void parse_error(const std::string& file, const std::string& what) {
    parse_error(file, 0, what);
}

enum class NumberStatus { ok, bad, non_finite };

/// Parses a whole token as a real number that fits a float. "nan", "inf" and values beyond
/// float range give non_finite; anything that is not entirely a number gives bad.
NumberStatus parse_real(std::string_view token, double& out);
/// Parses a whole token as a decimal integer (optional sign).
bool parse_integer(std::string_view token, long long& out);

/// Resolves `reference` (as written in a scene file, relative to `base_dir`) and checks that it
/// stays inside `scene_dir` after following symlinks. Returns the joined, lexically normal path.
/// Throws ParseError "FILE[:LINE]: refusing path escaping the scene folder: REF" otherwise.
std::filesystem::path resolve_inside(const std::filesystem::path& scene_dir,
                                     const std::filesystem::path& base_dir,
                                     const std::string& reference, const std::string& file,
                                     std::size_t line = 0);

/// Folder holding `path` ("." for a bare file name).
std::filesystem::path folder_of(const std::string& path);

/// Writes one warning line to stderr (never stdout).
void warn(const std::string& file, const std::string& what);

/// Throws ParseError "FILE: N triangles is more than the limit of M (--max-triangles)".
void check_triangle_budget(const std::string& file, std::uint64_t triangles, const ImportLimits& limits);

Scene load_obj(const std::string& path, const ImportLimits& limits);
Scene load_ply(const std::string& path, const ImportLimits& limits);
Scene load_gltf(const std::string& path, bool binary, const ImportLimits& limits);

}  // namespace boxwood::io_detail
