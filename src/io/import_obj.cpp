/// \file import_obj.cpp
/// OBJ (+MTL) import through tinyobjloader.
///
/// tinyobjloader is lenient where we must not be: it reads a missing or non-numeric coordinate
/// as 0, accepts nan/inf, only warns (naming the last line) about out-of-range indices, drops
/// faces with fewer than 3 vertices and stores a face's vertex count in an unsigned char. So a
/// cheap pre-scan validates every v/vt/vn/f/mtllib line first, with its line number, mirroring
/// the library's line splitting (\n, \r\n or a lone \r) so both agree on what each line holds.
#include <cstdint>
#include <limits>
#include <map>
#include <streambuf>
#include <istream>
#include <memory>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <tiny_obj_loader.h>

#include "io_util.h"

namespace boxwood::io_detail {
namespace {

namespace fs = std::filesystem;

/// Read-only streambuf over a buffer we already hold, so tinyobjloader reads it without a copy.
class MemoryBuffer : public std::streambuf {
public:
    MemoryBuffer(const char* begin, std::size_t size) {
        char* b = const_cast<char*>(begin);
        setg(b, b, b + size);
    }
};

bool is_space(char c) { return c == ' ' || c == '\t'; }

/// Splits on spaces/tabs (and stray '\r'), as tinyobjloader's token scanning does.
void split_tokens(std::string_view line, std::vector<std::string_view>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (is_space(line[i]) || line[i] == '\r')) ++i;
        std::size_t start = i;
        while (i < line.size() && !is_space(line[i]) && line[i] != '\r') ++i;
        if (i > start) out.push_back(line.substr(start, i - start));
    }
}

/// tinyobjloader's SplitString(' ', '\\') used for `mtllib` file names.
std::vector<std::string> split_mtllib(std::string_view s) {
    std::vector<std::string> elems;
    std::string token;
    bool escaping = false;
    for (char ch : s) {
        if (escaping) {
            escaping = false;
        } else if (ch == '\\') {
            escaping = true;
            continue;
        } else if (ch == ' ') {
            if (!token.empty()) elems.push_back(token);
            token.clear();
            continue;
        }
        token += ch;
    }
    elems.push_back(token);
    return elems;
}

struct PreScan {
    std::size_t vertices = 0, normals = 0, texcoords = 0, faces = 0, triangles = 0;
};

/// Resolves one OBJ index token part against the count seen so far (OBJ relative indices).
void check_index(std::string_view part, std::size_t count, const char* kind, const std::string& file,
                 std::size_t line) {
    long long value = 0;
    if (!parse_integer(part, value))
        parse_error(file, line, "bad " + std::string(kind) + " index '" + std::string(part) + "' in face");
    if (value == 0) parse_error(file, line, std::string(kind) + " index 0 in face (OBJ indices start at 1)");
    long long resolved = value > 0 ? value - 1 : static_cast<long long>(count) + value;
    if (resolved < 0 || resolved >= static_cast<long long>(count))
        parse_error(file, line,
                    std::string(kind) + " index " + std::string(part) + " out of range (" +
                        std::to_string(count) + " defined so far)");
}

void check_numbers(const std::vector<std::string_view>& tokens, std::size_t min_count, std::size_t max_count,
                   const char* what, const std::string& file, std::size_t line) {
    std::size_t n = tokens.size() - 1;
    if (n < min_count)
        parse_error(file, line,
                    std::string(what) + " needs " + std::to_string(min_count) + " numbers, got " + std::to_string(n));
    if (n > max_count)
        parse_error(file, line,
                    std::string(what) + " has " + std::to_string(n) + " numbers, at most " +
                        std::to_string(max_count) + " allowed");
    for (std::size_t i = 1; i < tokens.size(); ++i) {
        double value = 0;
        NumberStatus status = parse_real(tokens[i], value);
        if (status == NumberStatus::bad)
            parse_error(file, line, "bad number '" + std::string(tokens[i]) + "' in " + what);
        if (status == NumberStatus::non_finite)
            parse_error(file, line, "non-finite coordinate '" + std::string(tokens[i]) + "' in " + what);
    }
}

PreScan pre_scan(const std::string& text, const std::string& file, const fs::path& scene_dir) {
    PreScan scan;
    std::vector<std::string_view> tokens;
    std::size_t line_number = 0, pos = 0;
    const std::size_t size = text.size();
    while (pos < size) {
        std::size_t end = pos;
        while (end < size && text[end] != '\n' && text[end] != '\r') ++end;
        std::string_view line(text.data() + pos, end - pos);
        pos = end;
        if (pos < size && text[pos] == '\r') {
            ++pos;
            if (pos < size && text[pos] == '\n') ++pos;  // \r\n is one line end, a lone \r too
        } else if (pos < size) {
            ++pos;  // '\n'
        }
        ++line_number;

        std::size_t first = 0;
        while (first < line.size() && is_space(line[first])) ++first;
        line.remove_prefix(first);
        if (line.empty() || line[0] == '#') continue;
        if (line.find('\0') != std::string_view::npos)
            parse_error(file, line_number, "unexpected NUL byte (not a text OBJ file?)");

        auto starts = [&](std::string_view keyword) {
            return line.size() > keyword.size() && line.substr(0, keyword.size()) == keyword &&
                   is_space(line[keyword.size()]);
        };
        if (starts("v")) {
            split_tokens(line, tokens);
            check_numbers(tokens, 3, 7, "vertex", file, line_number);  // x y z [w | r g b [a]]
            ++scan.vertices;
        } else if (starts("vn")) {
            split_tokens(line, tokens);
            check_numbers(tokens, 3, 3, "normal", file, line_number);
            ++scan.normals;
        } else if (starts("vt")) {
            split_tokens(line, tokens);
            check_numbers(tokens, 1, 3, "texture coordinate", file, line_number);
            ++scan.texcoords;
        } else if (starts("f")) {
            split_tokens(line, tokens);
            std::size_t corners = tokens.size() - 1;
            if (corners < 3)
                parse_error(file, line_number, "face needs at least 3 vertices, got " + std::to_string(corners));
            if (corners > 255)  // tinyobjloader stores the count in an unsigned char
                parse_error(file, line_number, "face has " + std::to_string(corners) + " vertices, at most 255 supported");
            for (std::size_t i = 1; i < tokens.size(); ++i) {
                std::string_view t = tokens[i];
                std::size_t s1 = t.find('/');
                check_index(t.substr(0, s1), scan.vertices, "vertex", file, line_number);
                if (s1 == std::string_view::npos) continue;
                std::string_view rest = t.substr(s1 + 1);
                std::size_t s2 = rest.find('/');
                std::string_view vt = rest.substr(0, s2);
                if (!vt.empty()) check_index(vt, scan.texcoords, "texture coordinate", file, line_number);
                if (s2 != std::string_view::npos) {
                    std::string_view vn = rest.substr(s2 + 1);
                    if (vn.empty() || vn.find('/') != std::string_view::npos)
                        parse_error(file, line_number, "bad face vertex '" + std::string(t) + "'");
                    check_index(vn, scan.normals, "normal", file, line_number);
                } else if (vt.empty()) {
                    parse_error(file, line_number, "bad face vertex '" + std::string(t) + "'");
                }
            }
            ++scan.faces;
            scan.triangles += corners - 2;
        } else if (starts("mtllib")) {
            for (const std::string& name : split_mtllib(line.substr(7)))
                if (!name.empty()) resolve_inside(scene_dir, scene_dir, name, file, line_number);
        }
        if (scan.vertices > std::size_t(std::numeric_limits<int>::max()))
            parse_error(file, line_number, "too many vertices");
    }
    return scan;
}

/// Feeds tinyobjloader the .mtl files, refusing paths outside the scene folder and remembering
/// which file each material came from (map_Kd is relative to its .mtl).
class MtlReader : public tinyobj::MaterialReader {
public:
    MtlReader(fs::path scene_dir, std::string obj_file) : scene_dir_(std::move(scene_dir)), obj_file_(std::move(obj_file)) {}

    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* material_map, std::string* warn_text, std::string* err) override {
        fs::path path;
        try {
            path = resolve_inside(scene_dir_, scene_dir_, name, obj_file_);
        } catch (const ParseError& e) {
            if (error_.empty()) error_ = e.what();
            return false;
        }
        std::string text;
        try {
            text = read_whole_file(path.string());
        } catch (const IoError& e) {
            missing_.push_back(e.what());
            return false;
        }
        std::size_t before = materials->size();
        MemoryBuffer buffer(text.data(), text.size());
        std::istream stream(&buffer);
        tinyobj::LoadMtl(material_map, materials, &stream, warn_text, err);
        sources_.push_back({before, materials->size(), path});
        return true;
    }

    struct Source {
        std::size_t begin, end;
        fs::path mtl_path;
    };
    std::string error_;                 ///< first escaping path, thrown after LoadObj returns
    std::vector<std::string> missing_;  ///< unreadable .mtl files (warned about, not fatal)
    std::vector<Source> sources_;

private:
    fs::path scene_dir_;
    std::string obj_file_;
};

Material convert_material(const tinyobj::material_t& m) {
    Material out;
    out.name = m.name;
    out.diffuse = {float(m.diffuse[0]), float(m.diffuse[1]), float(m.diffuse[2])};
    out.specular = {float(m.specular[0]), float(m.specular[1]), float(m.specular[2])};
    out.emission = {float(m.emission[0]), float(m.emission[1]), float(m.emission[2])};
    out.shininess = float(m.shininess);
    out.ior = float(m.ior);
    out.dissolve = float(m.dissolve);
    out.illum = m.illum;
    return out;
}

/// Key of a de-indexed OBJ vertex: the (v, vt, vn) triple, with unused parts as -1.
struct Corner {
    int v, vt, vn;
    bool operator==(const Corner&) const = default;
};
struct CornerHash {
    std::size_t operator()(const Corner& c) const {
        std::uint64_t h = std::uint64_t(std::uint32_t(c.v)) * 0x9E3779B97F4A7C15ull;
        h ^= (std::uint64_t(std::uint32_t(c.vt)) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2));
        h ^= (std::uint64_t(std::uint32_t(c.vn)) + 0x85EBCA77C2B2AE63ull + (h << 6) + (h >> 2));
        return std::size_t(h);
    }
};

}  // namespace

Scene load_obj(const std::string& path, const ImportLimits& limits) {
    const std::string text = read_whole_file(path);
    if (text.empty()) parse_error(path, "empty file");
    const fs::path scene_dir = folder_of(path);
    const PreScan scan = pre_scan(text, path, scene_dir);
    if (scan.faces == 0) parse_error(path, "no triangles (no 'f' lines)");
    check_triangle_budget(path, scan.triangles, limits);

    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn_text, err;
    MtlReader reader(scene_dir, path);
    MemoryBuffer buffer(text.data(), text.size());
    std::istream stream(&buffer);
    // triangulate=false: we fan-triangulate ourselves so prim ids follow DESIGN.md s.3.
    bool ok = false;
    try {
        ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn_text, &err, &stream, &reader,
                              /*triangulate=*/false, /*default_vcols_fallback=*/false);
    } catch (const std::exception& e) {
        parse_error(path, std::string("tinyobjloader: ") + e.what());
    }
    if (!reader.error_.empty()) throw ParseError(reader.error_);
    if (!ok) parse_error(path, err.empty() ? "tinyobjloader failed" : err.substr(0, err.find('\n')));
    for (const std::string& missing : reader.missing_) warn(path, "material library not loaded, using defaults: " + missing);
    {
        // Warnings about unknown materials are worth one line each (deduplicated), nothing more.
        std::istringstream lines(warn_text);
        std::string line, last;
        int shown = 0;
        while (std::getline(lines, line))
            if (line.find("not found in .mtl") != std::string::npos && line != last && shown < 5) {
                warn(path, line);
                last = line;
                ++shown;
            }
    }
    if (attrib.vertices.size() != 3 * scan.vertices)
        parse_error(path, "tinyobjloader read " + std::to_string(attrib.vertices.size() / 3) + " vertices, the file has " +
                              std::to_string(scan.vertices));

    Scene scene;
    for (std::size_t i = 0; i < materials.size(); ++i) {
        Material m = convert_material(materials[i]);
        const tinyobj::material_t& src = materials[i];
        if (!src.diffuse_texname.empty()) {
            fs::path mtl_path = path;
            for (const auto& s : reader.sources_)
                if (i >= s.begin && i < s.end) mtl_path = s.mtl_path;
            try {
                m.diffuse_texture =
                    resolve_inside(scene_dir, folder_of(mtl_path.string()), src.diffuse_texname, mtl_path.string()).string();
            } catch (const ParseError& e) {
                throw ParseError(path + ": " + e.what());  // name the .obj too: it is what the user loaded
            }
        }
        scene.materials.push_back(std::move(m));
    }

    const int material_count = int(scene.materials.size());
    std::size_t face_total = 0;
    for (const tinyobj::shape_t& shape : shapes) {
        const tinyobj::mesh_t& sm = shape.mesh;
        if (sm.num_face_vertices.empty()) continue;
        // Keep normals / uvs only if every corner of this shape has them (keeps it simple).
        bool has_normals = !attrib.normals.empty(), has_uvs = !attrib.texcoords.empty();
        for (const tinyobj::index_t& idx : sm.indices) {
            has_normals &= idx.normal_index >= 0;
            has_uvs &= idx.texcoord_index >= 0;
        }
        Mesh mesh;
        mesh.name = shape.name;
        std::unordered_map<Corner, std::uint32_t, CornerHash> remap;
        remap.reserve(sm.indices.size());
        auto vertex_of = [&](const tinyobj::index_t& idx) -> std::uint32_t {
            Corner key{idx.vertex_index, has_uvs ? idx.texcoord_index : -1, has_normals ? idx.normal_index : -1};
            auto [it, inserted] = remap.try_emplace(key, std::uint32_t(mesh.positions.size() / 3));
            if (inserted) {
                for (int k = 0; k < 3; ++k) mesh.positions.push_back(float(attrib.vertices[3 * std::size_t(key.v) + k]));
                if (has_normals)
                    for (int k = 0; k < 3; ++k) mesh.normals.push_back(float(attrib.normals[3 * std::size_t(key.vn) + k]));
                if (has_uvs)
                    for (int k = 0; k < 2; ++k) mesh.uvs.push_back(float(attrib.texcoords[2 * std::size_t(key.vt) + k]));
            }
            return it->second;
        };
        bool any_material = false;
        std::size_t offset = 0;
        for (std::size_t f = 0; f < sm.num_face_vertices.size(); ++f) {
            const std::size_t n = sm.num_face_vertices[f];
            int material = f < sm.material_ids.size() ? sm.material_ids[f] : -1;
            if (material < -1 || material >= material_count) material = -1;
            any_material |= material >= 0;
            const std::uint32_t v0 = vertex_of(sm.indices[offset]);
            std::uint32_t prev = vertex_of(sm.indices[offset + 1]);
            for (std::size_t k = 2; k < n; ++k) {  // fan (v0, vk-1, vk)
                const std::uint32_t cur = vertex_of(sm.indices[offset + k]);
                mesh.indices.insert(mesh.indices.end(), {v0, prev, cur});
                mesh.material_ids.push_back(material);
                prev = cur;
            }
            offset += n;
            ++face_total;
        }
        if (!any_material) mesh.material_ids.clear();
        scene.meshes.push_back(std::move(mesh));
    }
    if (face_total != scan.faces)
        parse_error(path, "tinyobjloader read " + std::to_string(face_total) + " faces, the file has " +
                              std::to_string(scan.faces));
    return scene;
}

}  // namespace boxwood::io_detail
