/// \file import_ply.cpp
/// PLY import (ascii, binary little and big endian) through assimp.
///
/// assimp's PLY reader is fast and keeps vertex and face order, but trusts the file: with an
/// ascii body shorter than declared it repeats the last values and emits 1-index faces, a list
/// count larger than its values makes it read across records, and a truncated binary face list
/// makes it read past the data. So we parse the header ourselves, check the declared counts
/// against the file size before anything is allocated, then walk the whole body once (no
/// allocation per element) checking record structure, finite coordinates and index ranges.
/// Only a file that passes goes to assimp, from the same bytes we checked.
#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "io_util.h"

namespace boxwood::io_detail {
namespace {

enum class Format { ascii, binary_little, binary_big };

enum class Type { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

bool type_from_name(std::string_view name, Type& type) {
    static const std::array<std::pair<std::string_view, Type>, 16> names{{
        {"char", Type::int8},      {"int8", Type::int8},       {"uchar", Type::uint8},    {"uint8", Type::uint8},
        {"short", Type::int16},    {"int16", Type::int16},     {"ushort", Type::uint16},  {"uint16", Type::uint16},
        {"int", Type::int32},      {"int32", Type::int32},     {"uint", Type::uint32},    {"uint32", Type::uint32},
        {"float", Type::float32},  {"float32", Type::float32}, {"double", Type::float64}, {"float64", Type::float64},
    }};
    for (const auto& [n, t] : names)
        if (n == name) {
            type = t;
            return true;
        }
    return false;
}

std::size_t type_size(Type t) {
    switch (t) {
        case Type::int8: case Type::uint8: return 1;
        case Type::int16: case Type::uint16: return 2;
        case Type::int32: case Type::uint32: case Type::float32: return 4;
        case Type::float64: return 8;
    }
    return 1;
}
bool is_float(Type t) { return t == Type::float32 || t == Type::float64; }

struct Property {
    std::string name;
    bool is_list = false;
    Type count_type = Type::uint8;  // lists only
    Type type = Type::float32;
};

struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> properties;
    std::size_t header_line = 0;
};

struct Header {
    Format format = Format::ascii;
    std::vector<Element> elements;
    std::size_t body_offset = 0;
    std::size_t body_line = 0;  // line number of the first body line (ascii)
};

void split_words(std::string_view line, std::vector<std::string_view>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        std::size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > start) out.push_back(line.substr(start, i - start));
    }
}

Header parse_header(const std::string& data, const std::string& file) {
    Header header;
    std::vector<std::string_view> words;
    std::size_t pos = 0, line_number = 0;
    bool have_format = false;
    for (;;) {
        std::size_t end = data.find('\n', pos);
        if (end == std::string::npos) {
            if (data.find('\r', pos) != std::string::npos)
                parse_error(file, line_number + 1, "header lines end with a lone \\r (old Mac line ends): use \\n or \\r\\n");
            parse_error(file, "header has no end_header line (truncated or not a PLY file)");
        }
        std::string_view line(data.data() + pos, end - pos);
        pos = end + 1;
        ++line_number;
        if (line_number == 1) {
            if (line != "ply" && line != "ply\r") parse_error(file, 1, "not a PLY file (first line is not 'ply')");
            continue;
        }
        if (line.find('\0') != std::string_view::npos) parse_error(file, line_number, "NUL byte in the header");
        // assimp also ends a header line at a lone "\r" or a form feed: "comment x\relement f 4000000000"
        // is one comment here and a huge element there, whose records it would allocate.
        if (line.find('\f') != std::string_view::npos || line.substr(0, line.size() - 1).find('\r') != std::string_view::npos)
            parse_error(file, line_number, "a carriage return or form feed inside a header line (lines end with \\n or \\r\\n)");
        split_words(line, words);
        if (words.empty()) continue;
        const std::string_view key = words[0];
        if (key == "comment" || key == "obj_info") continue;
        if (key == "end_header") break;
        if (key == "format") {
            // A second format line (found by fuzz_ply: assimp leaks a reader on it).
            if (have_format) parse_error(file, line_number, "a second format line");
            if (words.size() != 3) parse_error(file, line_number, "bad format line");
            if (words[1] == "ascii") header.format = Format::ascii;
            else if (words[1] == "binary_little_endian") header.format = Format::binary_little;
            else if (words[1] == "binary_big_endian") header.format = Format::binary_big;
            else parse_error(file, line_number, "unknown PLY format '" + std::string(words[1]) + "'");
            if (words[2] != "1.0") parse_error(file, line_number, "unsupported PLY version '" + std::string(words[2]) + "'");
            have_format = true;
        } else if (key == "element") {
            if (!have_format) parse_error(file, line_number, "element before the format line");
            long long count = 0;
            if (words.size() != 3 || !parse_integer(words[2], count) || count < 0)
                parse_error(file, line_number, "bad element line (expected 'element NAME COUNT')");
            header.elements.push_back({std::string(words[1]), std::uint64_t(count), {}, line_number});
        } else if (key == "property") {
            if (header.elements.empty()) parse_error(file, line_number, "property before any element");
            Property p;
            if (words.size() == 5 && words[1] == "list") {
                p.is_list = true;
                if (!type_from_name(words[2], p.count_type) || !type_from_name(words[3], p.type))
                    parse_error(file, line_number, "unknown property type in list property");
                if (is_float(p.count_type)) parse_error(file, line_number, "list count type must be an integer type");
                p.name = words[4];
            } else if (words.size() == 3) {
                if (!type_from_name(words[1], p.type))
                    parse_error(file, line_number, "unknown property type '" + std::string(words[1]) + "'");
                p.name = words[2];
            } else {
                parse_error(file, line_number, "bad property line");
            }
            header.elements.back().properties.push_back(std::move(p));
        } else {
            parse_error(file, line_number, "unknown header keyword '" + std::string(key) + "'");
        }
    }
    if (!have_format) parse_error(file, "header has no format line");
    header.body_offset = pos;
    header.body_line = line_number + 1;
    return header;
}

/// Reads one binary scalar as double (integers exactly up to 2^53, which covers them all).
template <bool Swap>
double read_scalar(const unsigned char* p, Type t) {
    auto load = [&](auto value) {
        std::memcpy(&value, p, sizeof(value));
        if constexpr (Swap) {
            if constexpr (sizeof(value) == 2) { std::uint16_t u; std::memcpy(&u, &value, 2); u = std::uint16_t((u >> 8) | (u << 8)); std::memcpy(&value, &u, 2); }
            if constexpr (sizeof(value) == 4) { std::uint32_t u; std::memcpy(&u, &value, 4); u = __builtin_bswap32(u); std::memcpy(&value, &u, 4); }
            if constexpr (sizeof(value) == 8) { std::uint64_t u; std::memcpy(&u, &value, 8); u = __builtin_bswap64(u); std::memcpy(&value, &u, 8); }
        }
        return double(value);
    };
    switch (t) {
        case Type::int8: return load(std::int8_t{});
        case Type::uint8: return load(std::uint8_t{});
        case Type::int16: return load(std::int16_t{});
        case Type::uint16: return load(std::uint16_t{});
        case Type::int32: return load(std::int32_t{});
        case Type::uint32: return load(std::uint32_t{});
        case Type::float32: return load(float{});
        case Type::float64: return load(double{});
    }
    return 0;
}

struct Layout {
    std::size_t vertex_element = SIZE_MAX, face_element = SIZE_MAX;
    std::array<std::size_t, 3> xyz{SIZE_MAX, SIZE_MAX, SIZE_MAX};  // property indices in the vertex element
    std::size_t face_list = SIZE_MAX;                               // property index in the face element
};

Layout find_layout(const Header& header, const std::string& file) {
    Layout layout;
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
        const Element& el = header.elements[e];
        if (el.name == "vertex" && layout.vertex_element == SIZE_MAX) layout.vertex_element = e;
        if (el.name == "face" && layout.face_element == SIZE_MAX) layout.face_element = e;
    }
    if (layout.vertex_element == SIZE_MAX) parse_error(file, "no 'element vertex' in the header");
    const Element& vertex = header.elements[layout.vertex_element];
    for (std::size_t p = 0; p < vertex.properties.size(); ++p)
        for (int axis = 0; axis < 3; ++axis)
            if (vertex.properties[p].name == std::string(1, char('x' + axis)) && !vertex.properties[p].is_list)
                layout.xyz[axis] = p;
    for (int axis = 0; axis < 3; ++axis)
        if (layout.xyz[axis] == SIZE_MAX)
            parse_error(file, vertex.header_line, std::string("vertex element has no '") + char('x' + axis) + "' property");
    if (layout.face_element == SIZE_MAX) parse_error(file, "no triangles (no 'element face' in the header)");
    const Element& face = header.elements[layout.face_element];
    for (std::size_t p = 0; p < face.properties.size(); ++p)
        if (face.properties[p].is_list &&
            (face.properties[p].name == "vertex_indices" || face.properties[p].name == "vertex_index"))
            layout.face_list = p;
    if (layout.face_list == SIZE_MAX)
        parse_error(file, face.header_line, "face element has no 'vertex_indices' list property");
    if (is_float(face.properties[layout.face_list].type))
        parse_error(file, face.header_line, "face vertex indices must be integers");
    if (vertex.count > std::numeric_limits<std::uint32_t>::max() - 1)
        parse_error(file, vertex.header_line, std::to_string(vertex.count) + " vertices: too many (32-bit indices)");
    return layout;
}

/// Checks declared counts against the bytes present before anything is walked or allocated.
void check_declared_size(const Header& header, std::size_t body_size, const std::string& file) {
    for (const Element& el : header.elements) {
        std::uint64_t min_record = 0;
        for (const Property& p : el.properties)
            min_record += header.format == Format::ascii ? 2 : type_size(p.is_list ? p.count_type : p.type);
        // An element without properties holds no data, yet walking its count would take forever.
        if (el.properties.empty() && el.count > 0)
            parse_error(file, el.header_line,
                        "element '" + el.name + "' declares " + std::to_string(el.count) +
                            " records but has no properties");
        if (min_record == 0) continue;
        // ascii: every value takes at least one character and one separator (the last may be EOF).
        if (el.count > (std::uint64_t(body_size) + 1) / min_record)
            parse_error(file, el.header_line,
                        "header declares " + std::to_string(el.count) + " " + el.name + " elements (at least " +
                            std::to_string(min_record) + " bytes each) but only " + std::to_string(body_size) +
                            " bytes follow the header");
    }
}

template <bool Swap>
void walk_binary(const Header& header, const Layout& layout, const std::string& data, const std::string& file,
                 std::size_t& triangles) {
    const unsigned char* p = reinterpret_cast<const unsigned char*>(data.data()) + header.body_offset;
    const unsigned char* end = reinterpret_cast<const unsigned char*>(data.data()) + data.size();
    const double vertex_count = double(header.elements[layout.vertex_element].count);
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
        const Element& el = header.elements[e];
        const bool is_vertex = e == layout.vertex_element, is_face = e == layout.face_element;
        for (std::uint64_t i = 0; i < el.count; ++i) {
            for (std::size_t k = 0; k < el.properties.size(); ++k) {
                const Property& prop = el.properties[k];
                auto truncated = [&] {
                    parse_error(file, "truncated: data ends inside " + el.name + " " + std::to_string(i) + " of " +
                                          std::to_string(el.count) + " declared");
                };
                if (!prop.is_list) {
                    const std::size_t size = type_size(prop.type);
                    if (std::size_t(end - p) < size) truncated();
                    if (is_vertex && is_float(prop.type) &&
                        (k == layout.xyz[0] || k == layout.xyz[1] || k == layout.xyz[2]) &&
                        !std::isfinite(read_scalar<Swap>(p, prop.type)))
                        parse_error(file, "vertex " + std::to_string(i) + " has a non-finite coordinate");
                    p += size;
                    continue;
                }
                const std::size_t count_size = type_size(prop.count_type);
                if (std::size_t(end - p) < count_size) truncated();
                const double count = read_scalar<Swap>(p, prop.count_type);
                p += count_size;
                if (count < 0) parse_error(file, el.name + " " + std::to_string(i) + " has a negative list length");
                const std::size_t item = type_size(prop.type);
                if (double(std::size_t(end - p) / item) < count) truncated();
                const std::size_t n = std::size_t(count);
                if (is_face && k == layout.face_list) {
                    if (n < 3) parse_error(file, "face " + std::to_string(i) + " has " + std::to_string(n) + " vertices (at least 3 needed)");
                    for (std::size_t j = 0; j < n; ++j) {
                        const double index = read_scalar<Swap>(p + j * item, prop.type);
                        if (index < 0 || index >= vertex_count)
                            parse_error(file, "face " + std::to_string(i) + " has vertex index " +
                                                  std::to_string(static_cast<long long>(index)) + " out of range (" +
                                                  std::to_string(el.count == 0 ? 0 : std::uint64_t(vertex_count)) + " vertices)");
                    }
                    triangles += n - 2;
                }
                p += n * item;
            }
        }
    }
}

void walk_ascii(const Header& header, const Layout& layout, const std::string& data, const std::string& file,
                std::size_t& triangles) {
    std::size_t pos = header.body_offset, line = header.body_line;
    const std::size_t size = data.size();
    // assimp takes one record per line, so where its lines and these differ, every later value
    // shifts by one for it (a vertex coordinate read as a face's list count made it allocate
    // 32 GiB; found by fuzz_ply). Its lines end at "\n", "\r\n" or a lone "\r", so these do too;
    // and it reads a blank line as an empty record, or after a run of two line ends drops the next
    // line, so records must be on consecutive lines (checked below).
    auto line_end_at = [&](std::size_t i) {
        return data[i] == '\n' || (data[i] == '\r' && (i + 1 >= size || data[i + 1] != '\n'));
    };
    // Next whitespace-separated token, tracking its line number.
    auto next = [&](std::string_view& token, std::size_t& token_line) -> bool {
        while (pos < size && (data[pos] == ' ' || data[pos] == '\t' || data[pos] == '\r' || data[pos] == '\n')) {
            if (line_end_at(pos)) ++line;
            ++pos;
        }
        if (pos >= size) return false;
        std::size_t start = pos;
        while (pos < size && data[pos] != ' ' && data[pos] != '\t' && data[pos] != '\r' && data[pos] != '\n') ++pos;
        token = std::string_view(data.data() + start, pos - start);
        token_line = line;
        return true;
    };
    const std::uint64_t vertex_count = header.elements[layout.vertex_element].count;
    std::string_view token;
    std::size_t token_line = 0;
    std::size_t expected_line = header.body_line;  // each record starts on the line after the last
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
        const Element& el = header.elements[e];
        const bool is_face = e == layout.face_element;
        for (std::uint64_t i = 0; i < el.count; ++i) {
            std::size_t record_line = 0;
            for (std::size_t k = 0; k < el.properties.size(); ++k) {
                const Property& prop = el.properties[k];
                auto value = [&](Type type, const char* what) -> double {
                    if (!next(token, token_line))
                        parse_error(file, line, "unexpected end of file in " + el.name + " " + std::to_string(i) + " of " +
                                                    std::to_string(el.count) + " declared");
                    if (record_line == 0) {
                        record_line = token_line;
                        if (record_line != expected_line)
                            parse_error(file, expected_line, "a blank line inside the body, before " + el.name + " " +
                                                                 std::to_string(i) + " (records must be on consecutive lines)");
                    }
                    // One record per line: a value on a later line means the previous record was short.
                    if (token_line != record_line)
                        parse_error(file, record_line, el.name + " " + std::to_string(i) + " has too few values");
                    if (is_float(type)) {
                        double v = 0;
                        NumberStatus status = parse_real(token, v);
                        if (status == NumberStatus::bad)
                            parse_error(file, token_line, "bad number '" + std::string(token) + "' in " + what);
                        if (status == NumberStatus::non_finite)
                            parse_error(file, token_line, "non-finite value '" + std::string(token) + "' in " + what);
                        return v;
                    }
                    long long v = 0;
                    if (!parse_integer(token, v))
                        parse_error(file, token_line, "bad integer '" + std::string(token) + "' in " + what);
                    return double(v);
                };
                const std::string what = el.name + " " + std::to_string(i);
                if (!prop.is_list) {
                    value(prop.type, what.c_str());
                    continue;
                }
                const double count = value(prop.count_type, what.c_str());
                if (count < 0) parse_error(file, token_line, what + " has a negative list length");
                if (is_face && k == layout.face_list && count < 3)
                    parse_error(file, token_line, "face " + std::to_string(i) + " has " + std::to_string(std::int64_t(count)) + " vertices (at least 3 needed)");
                for (std::uint64_t j = 0; j < std::uint64_t(count); ++j) {
                    const double index = value(prop.type, what.c_str());
                    if (is_face && k == layout.face_list && (index < 0 || index >= double(vertex_count)))
                        parse_error(file, token_line, "face " + std::to_string(i) + " has vertex index " +
                                                          std::string(token) + " out of range (" + std::to_string(vertex_count) + " vertices)");
                }
                if (is_face && k == layout.face_list) triangles += std::size_t(count) - 2;
            }
            expected_line = record_line + 1;
            // Anything left on the record's line is a value the header did not declare.
            std::size_t probe = pos;
            while (probe < size && (data[probe] == ' ' || data[probe] == '\t')) ++probe;
            if (record_line != 0 && probe < size && data[probe] != '\n' && data[probe] != '\r')
                parse_error(file, record_line, el.name + " " + std::to_string(i) + " has more values than the header declares");
        }
    }
}

}  // namespace

Scene load_ply(const std::string& path, const ImportLimits& limits) {
    const std::string data = read_whole_file(path);
    if (data.empty()) parse_error(path, "empty file");
    const Header header = parse_header(data, path);
    check_declared_size(header, data.size() - header.body_offset, path);  // before anything else trusts a count
    const Layout layout = find_layout(header, path);

    std::size_t triangles = 0;
    constexpr bool little_host = std::endian::native == std::endian::little;
    switch (header.format) {
        case Format::ascii: walk_ascii(header, layout, data, path, triangles); break;
        case Format::binary_little:
            if constexpr (little_host) walk_binary<false>(header, layout, data, path, triangles);
            else walk_binary<true>(header, layout, data, path, triangles);
            break;
        case Format::binary_big:
            if constexpr (little_host) walk_binary<true>(header, layout, data, path, triangles);
            else walk_binary<false>(header, layout, data, path, triangles);
            break;
    }
    if (triangles == 0) parse_error(path, "no triangles");
    check_triangle_budget(path, triangles, limits);

    Assimp::Importer importer;
    const aiScene* ai = nullptr;
    try {
        ai = importer.ReadFileFromMemory(data.data(), data.size(), 0, "ply");
    } catch (const std::exception& e) {
        parse_error(path, std::string("assimp: ") + e.what());
    }
    if (ai == nullptr) parse_error(path, std::string("assimp: ") + importer.GetErrorString());

    const std::uint64_t vertex_count = header.elements[layout.vertex_element].count;
    const std::uint64_t face_count = header.elements[layout.face_element].count;
    if (ai->mNumMeshes != 1 || ai->mMeshes[0]->mNumVertices != vertex_count || ai->mMeshes[0]->mNumFaces != face_count)
        parse_error(path, "assimp's result does not match the header's counts");
    const aiMesh& am = *ai->mMeshes[0];

    Scene scene;
    Mesh mesh;
    mesh.name = am.mName.C_Str();
    mesh.positions.resize(3 * std::size_t(vertex_count));
    for (std::size_t v = 0; v < vertex_count; ++v) {
        mesh.positions[3 * v] = am.mVertices[v].x;
        mesh.positions[3 * v + 1] = am.mVertices[v].y;
        mesh.positions[3 * v + 2] = am.mVertices[v].z;
    }
    if (am.mNormals != nullptr) {
        mesh.normals.resize(3 * std::size_t(vertex_count));
        for (std::size_t v = 0; v < vertex_count; ++v) {
            mesh.normals[3 * v] = am.mNormals[v].x;
            mesh.normals[3 * v + 1] = am.mNormals[v].y;
            mesh.normals[3 * v + 2] = am.mNormals[v].z;
        }
    }
    if (am.mTextureCoords[0] != nullptr) {
        mesh.uvs.resize(2 * std::size_t(vertex_count));
        for (std::size_t v = 0; v < vertex_count; ++v) {
            mesh.uvs[2 * v] = am.mTextureCoords[0][v].x;
            mesh.uvs[2 * v + 1] = am.mTextureCoords[0][v].y;
        }
    }
    mesh.indices.reserve(3 * triangles);
    for (std::size_t f = 0; f < am.mNumFaces; ++f) {
        const aiFace& face = am.mFaces[f];
        for (unsigned k = 0; k < face.mNumIndices; ++k)
            if (face.mIndices[k] >= vertex_count) parse_error(path, "face " + std::to_string(f) + " has an index out of range");
        for (unsigned k = 2; k < face.mNumIndices; ++k)  // fan (v0, vk-1, vk)
            mesh.indices.insert(mesh.indices.end(), {face.mIndices[0], face.mIndices[k - 1], face.mIndices[k]});
    }
    if (mesh.triangle_count() != triangles) parse_error(path, "assimp's faces do not match the file's");
    scene.meshes.push_back(std::move(mesh));
    return scene;
}

}  // namespace boxwood::io_detail
