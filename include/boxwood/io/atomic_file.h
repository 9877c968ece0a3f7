#pragma once
/// \file atomic_file.h
/// Outputs appear under their final name only when complete: every writer writes a temporary
/// file beside the destination (same folder, so the same file system) and renames it into
/// place. A process killed at any moment leaves at most a hidden ".NAME.boxwood-tmp.*" file,
/// never a truncated file under NAME.
#include <cstddef>
#include <string>

namespace boxwood {

/// A fresh temporary name beside `path`: ".NAME.boxwood-tmp.<pid>.<counter>".
std::string temp_name_beside(const std::string& path);

/// Flushes `temp` to disk and renames it over `path`. On failure removes `temp` and throws
/// IoError naming `path`.
void commit_temp_file(const std::string& temp, const std::string& path);

/// Writes `size` bytes to a temporary file beside `path`, then commits it. Throws IoError
/// naming `path` (and removes the temporary file) on any failure.
void write_file_atomically(const std::string& path, const void* bytes, std::size_t size);

}  // namespace boxwood
