/// \file ray_file.cpp
/// Binary .rays / .hits / .occ files (DESIGN.md s.4): raw little-endian records, no header.
#include "boxwood/io/ray_file.h"

#include <bit>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "boxwood/core/error.h"
#include "boxwood/io/atomic_file.h"

namespace boxwood {

// Ray and Hit are laid out exactly like their records, so on a little-endian host a file is
// the array itself. A big-endian port would byte-swap here; none is planned.
static_assert(std::endian::native == std::endian::little, "ray files are little-endian; add byte swapping");

namespace {

namespace fs = std::filesystem;

template <class Record>
std::vector<Record> read_records(const std::string& path, const char* unit) {
    std::error_code ec;
    auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw IoError(path + ": no such file");
    if (fs::is_directory(status)) throw IoError(path + ": is a directory, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open for reading");
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) throw IoError(path + ": cannot determine the file size");
    if (std::size_t(size) % sizeof(Record) != 0)
        throw ParseError(path + ": size " + std::to_string(size) + " is not a multiple of " +
                         std::to_string(sizeof(Record)) + " bytes (one " + unit + ")");
    in.seekg(0, std::ios::beg);
    std::vector<Record> records(std::size_t(size) / sizeof(Record));
    in.read(reinterpret_cast<char*>(records.data()), size);
    if (in.gcount() != size) throw IoError(path + ": read failed");
    return records;
}

}  // namespace

std::vector<Ray> read_rays(const std::string& path) { return read_records<Ray>(path, "ray"); }

void write_rays(const std::string& path, std::span<const Ray> rays) {
    write_file_atomically(path, rays.data(), rays.size_bytes());
}

void write_hits(const std::string& path, std::span<const Hit> hits) {
    write_file_atomically(path, hits.data(), hits.size_bytes());
}

std::vector<Hit> read_hits(const std::string& path) { return read_records<Hit>(path, "hit"); }

void write_occlusion(const std::string& path, std::span<const std::uint8_t> occluded) {
    std::vector<std::uint8_t> bytes(occluded.begin(), occluded.end());
    for (std::uint8_t& b : bytes) b = b != 0 ? 1 : 0;  // the format promises exactly 0 or 1
    write_file_atomically(path, bytes.data(), bytes.size());
}

}  // namespace boxwood
