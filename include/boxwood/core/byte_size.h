#pragma once
/// \file byte_size.h
/// Memory sizes in messages ("1.5 GiB") and on the command line ("512M", "8G", "2.5GiB").
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include <unistd.h>

namespace boxwood {

/// This machine's physical memory in bytes (64 GiB when the system does not say).
inline std::uint64_t physical_memory_bytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : std::uint64_t(64) << 30;
}

/// "12 bytes", "3.4 KiB", "512.0 MiB", "23.5 GiB" (powers of 1024).
inline std::string format_bytes(double bytes) {
    static const char* const units[] = {"KiB", "MiB", "GiB", "TiB", "PiB"};
    char buf[48];
    if (!(bytes >= 1024.0)) {
        std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
        return buf;
    }
    int u = -1;
    while (bytes >= 1024.0 && u < 4) bytes /= 1024.0, ++u;
    std::snprintf(buf, sizeof buf, "%.1f %s", bytes, units[u]);
    return buf;
}

/// Parses a positive size in bytes: a number (decimals allowed) and an optional unit K, M, G or
/// T (powers of 1024; case-insensitive, "KiB" / "KB" / "K" alike), e.g. "4096", "512M", "1.5G".
/// Empty on anything else, on 0 and on sizes past 2^62.
inline std::optional<std::uint64_t> parse_byte_size(const std::string& text) {
    std::size_t i = 0;
    while (i < text.size() && ((text[i] >= '0' && text[i] <= '9') || text[i] == '.')) ++i;
    const std::string number = text.substr(0, i);
    if (number.empty() || number.find('.') != number.rfind('.') || number == ".") return std::nullopt;
    std::string unit = text.substr(i);
    for (char& c : unit) c = char(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
    if (unit.size() == 3 && unit.substr(1) == "IB" && unit[0] != 'B') unit.resize(1);
    else if (unit.size() == 2 && unit[1] == 'B' && unit[0] != 'B') unit.resize(1);
    double scale;
    if (unit.empty() || unit == "B") scale = 1.0;
    else if (unit == "K") scale = 1024.0;
    else if (unit == "M") scale = 1024.0 * 1024.0;
    else if (unit == "G") scale = 1024.0 * 1024.0 * 1024.0;
    else if (unit == "T") scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
    else return std::nullopt;
    const double bytes = std::floor(std::strtod(number.c_str(), nullptr) * scale);
    if (!(bytes >= 1.0) || !(bytes <= 0x1p62)) return std::nullopt;
    return std::uint64_t(bytes);
}

}  // namespace boxwood
