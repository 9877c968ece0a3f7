#pragma once
/// \file strings.h
/// Small string helpers for messages and help texts.
#include <algorithm>
#include <string>
#include <vector>

namespace boxwood {

/// "a, b, c": the accepted names listed in an error message or a --help line.
inline std::string join_names(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
    return out;
}

inline bool contains_name(const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace boxwood
