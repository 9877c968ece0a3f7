/// \file import_gltf.cpp
/// glTF 2.0 import (.gltf with external or data-URI buffers, and .glb) through tinygltf.
///
/// Before tinygltf sees the file we check it ourselves: the GLB container (tinygltf 2.7.0's BIN
/// chunk bound check forgets the 8-byte chunk header), the JSON syntax and nesting depth
/// (tinygltf converts extras recursively), and every buffer/image URI against the scene folder
/// (tinygltf also searches the current directory). Our filesystem callbacks only open files
/// inside the scene folder, and hand back a placeholder for images: images are never decoded
/// at load time, only their resolved path is kept. Accessors are bounds-checked against their
/// buffer views before any element is read.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <numbers>
#include <set>
#include <vector>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "io_util.h"

namespace boxwood::io_detail {
namespace {

namespace fs = std::filesystem;

constexpr int max_json_depth = 64;

struct Context {
    std::string file;
    fs::path scene_dir;
    fs::path scene_root;             // canonical scene folder
    std::set<std::string> images;    // resolved image paths: read as a placeholder, not loaded
    ImportLimits limits;
    std::uint64_t triangles = 0;     // so far, over every node instance
};

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

/// Percent-decoding, as tinygltf applies to URIs before opening them.
std::string url_decode(const std::string& uri) {
    std::string out;
    for (std::size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
            out += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

std::string canonical_key(const std::string& path) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
    return ec ? std::string() : p.string();
}

bool inside_root(const Context& ctx, const std::string& path) {
    std::string key = canonical_key(path);
    std::string root = ctx.scene_root.string();
    return !key.empty() && key.size() > root.size() && key.compare(0, root.size(), root) == 0 &&
           (root.back() == '/' || key[root.size()] == '/');
}

// tinygltf filesystem callbacks: only files inside the scene folder exist for it.
bool fs_file_exists(const std::string& path, void* user) {
    const Context& ctx = *static_cast<const Context*>(user);
    std::error_code ec;
    return inside_root(ctx, path) && fs::is_regular_file(path, ec);
}
std::string fs_expand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    const Context& ctx = *static_cast<const Context*>(user);
    if (!inside_root(ctx, path)) {
        if (err) *err += "refusing path escaping the scene folder: " + path;
        return false;
    }
    if (ctx.images.count(canonical_key(path))) {
        out->assign(1, 0);  // images are not decoded at load time: a placeholder byte will do
        return true;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (err) *err += "cannot open " + path;
        return false;
    }
    out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "writing is not supported";
    return false;
}
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;  // keep image->uri, decode nothing
}

std::uint32_t read_u32(const std::string& data, std::size_t offset) {
    std::uint32_t v;
    std::memcpy(&v, data.data() + offset, 4);
    if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap32(v);
    return v;
}

/// Validates the GLB container and returns the JSON chunk.
std::string_view glb_json(const std::string& data, const std::string& file) {
    if (data.size() < 20) parse_error(file, "not a GLB file (too short for its header)");
    if (data.compare(0, 4, "glTF") != 0) parse_error(file, "not a GLB file (bad magic)");
    if (read_u32(data, 4) != 2) parse_error(file, "unsupported GLB version " + std::to_string(read_u32(data, 4)));
    const std::uint64_t length = read_u32(data, 8);
    if (length > data.size()) parse_error(file, "truncated: header says " + std::to_string(length) + " bytes, file has " + std::to_string(data.size()));
    const std::uint64_t json_length = read_u32(data, 12);
    if (read_u32(data, 16) != 0x4E4F534Au) parse_error(file, "first GLB chunk is not JSON");
    if (json_length == 0 || 20 + json_length > length) parse_error(file, "JSON chunk exceeds the file");
    const std::uint64_t bin = 20 + ((json_length + 3) & ~std::uint64_t(3));
    if (bin + 8 <= length) {
        const std::uint64_t bin_length = read_u32(data, std::size_t(bin));
        if (bin + 8 + bin_length > length) parse_error(file, "BIN chunk exceeds the file");
    }
    return std::string_view(data.data() + 20, std::size_t(json_length));
}

/// Parses the JSON (nlohmann's parser is iterative; depth is capped for tinygltf's sake) and
/// checks every buffer and image URI against the scene folder.
void pre_check_json(std::string_view text, Context& ctx) {
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(
            text.begin(), text.end(),
            [](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
                if (depth > max_json_depth) throw std::length_error("JSON nested too deeply");
                return true;
            });
    } catch (const nlohmann::json::parse_error& e) {
        std::size_t line = 1;
        for (std::size_t i = 0; i < e.byte && i < text.size(); ++i) line += text[i] == '\n';
        std::string what = e.what();
        std::size_t colon = what.find(": ");  // drop nlohmann's "[json.exception...] parse error at ..." prefix
        parse_error(ctx.file, line, "invalid JSON: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
    } catch (const std::length_error&) {
        parse_error(ctx.file, "JSON nested deeper than " + std::to_string(max_json_depth) + " levels");
    } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range for 1e9999
        std::string what = e.what();
        std::size_t bracket = what.find("] ");
        parse_error(ctx.file, "invalid JSON: " + (bracket == std::string::npos ? what : what.substr(bracket + 2)));
    }
    if (!doc.is_object()) parse_error(ctx.file, "glTF JSON is not an object");
    for (const char* kind : {"buffers", "images"}) {
        auto it = doc.find(kind);
        if (it == doc.end() || !it->is_array()) continue;
        for (const auto& entry : *it) {
            if (!entry.is_object()) continue;
            auto uri = entry.find("uri");
            if (uri == entry.end() || !uri->is_string()) continue;
            const std::string text_uri = uri->get<std::string>();
            if (is_data_uri(text_uri)) continue;
            fs::path resolved = resolve_inside(ctx.scene_dir, ctx.scene_dir, url_decode(text_uri), ctx.file);
            if (std::string(kind) == "images") ctx.images.insert(canonical_key(resolved.string()));
        }
    }
}

/// Column-major 4x4 matrix, as glTF stores them.
using Mat4 = std::array<double, 16>;
constexpr Mat4 identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Mat4 multiply(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
            r[c * 4 + row] = s;
        }
    return r;
}

Mat4 local_matrix(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) {
        Mat4 m;
        for (int i = 0; i < 16; ++i) m[i] = node.matrix[i];
        return m;
    }
    // M = T * R * S
    double tx = 0, ty = 0, tz = 0, qx = 0, qy = 0, qz = 0, qw = 1, sx = 1, sy = 1, sz = 1;
    if (node.translation.size() == 3) tx = node.translation[0], ty = node.translation[1], tz = node.translation[2];
    if (node.rotation.size() == 4) qx = node.rotation[0], qy = node.rotation[1], qz = node.rotation[2], qw = node.rotation[3];
    if (node.scale.size() == 3) sx = node.scale[0], sy = node.scale[1], sz = node.scale[2];
    const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    if (n > 0) qx /= n, qy /= n, qz /= n, qw /= n;
    const double r00 = 1 - 2 * (qy * qy + qz * qz), r01 = 2 * (qx * qy - qz * qw), r02 = 2 * (qx * qz + qy * qw);
    const double r10 = 2 * (qx * qy + qz * qw), r11 = 1 - 2 * (qx * qx + qz * qz), r12 = 2 * (qy * qz - qx * qw);
    const double r20 = 2 * (qx * qz - qy * qw), r21 = 2 * (qy * qz + qx * qw), r22 = 1 - 2 * (qx * qx + qy * qy);
    return {r00 * sx, r10 * sx, r20 * sx, 0, r01 * sy, r11 * sy, r21 * sy, 0,
            r02 * sz, r12 * sz, r22 * sz, 0, tx, ty, tz, 1};
}

Vec3 transform_point(const Mat4& m, const float* p) {
    return {float(m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12]),
            float(m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13]),
            float(m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14])};
}
Vec3 transform_direction(const Mat4& m, double x, double y, double z) {
    return {float(m[0] * x + m[4] * y + m[8] * z), float(m[1] * x + m[5] * y + m[9] * z),
            float(m[2] * x + m[6] * y + m[10] * z)};
}

/// Inverse transpose of the upper 3x3 (for normals), as a column-major 4x4 with no translation.
Mat4 normal_matrix(const Mat4& m) {
    const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    if (det == 0 || !std::isfinite(det)) return identity;
    // cofactor matrix / det = inverse transpose
    const double inv = 1.0 / det;
    Mat4 r = identity;
    r[0] = (e * i - f * h) * inv, r[4] = -(d * i - f * g) * inv, r[8] = (d * h - e * g) * inv;
    r[1] = -(b * i - c * h) * inv, r[5] = (a * i - c * g) * inv, r[9] = -(a * h - b * g) * inv;
    r[2] = (b * f - c * e) * inv, r[6] = -(a * f - c * d) * inv, r[10] = (a * e - b * d) * inv;
    return r;
}

/// A bounds-checked view of an accessor's elements.
struct AccessorView {
    const unsigned char* data = nullptr;
    std::size_t count = 0, stride = 0;
    int component_type = 0, components = 0;
};

AccessorView view_accessor(const tinygltf::Model& model, int index, const std::string& what, const Context& ctx) {
    if (index < 0 || std::size_t(index) >= model.accessors.size())
        parse_error(ctx.file, what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& acc = model.accessors[std::size_t(index)];
    const std::string name = what + " (accessor " + std::to_string(index) + ")";
    if (acc.sparse.isSparse) parse_error(ctx.file, name + ": sparse accessors are not supported");
    if (acc.bufferView < 0 || std::size_t(acc.bufferView) >= model.bufferViews.size())
        parse_error(ctx.file, name + ": has no valid bufferView");
    const tinygltf::BufferView& bv = model.bufferViews[std::size_t(acc.bufferView)];
    if (bv.buffer < 0 || std::size_t(bv.buffer) >= model.buffers.size())
        parse_error(ctx.file, name + ": bufferView refers to a missing buffer");
    const tinygltf::Buffer& buffer = model.buffers[std::size_t(bv.buffer)];
    const int component_size = tinygltf::GetComponentSizeInBytes(std::uint32_t(acc.componentType));
    const int components = tinygltf::GetNumComponentsInType(std::uint32_t(acc.type));
    if (component_size <= 0 || components <= 0) parse_error(ctx.file, name + ": bad component or element type");
    const std::uint64_t element = std::uint64_t(component_size) * std::uint64_t(components);
    const std::uint64_t stride = bv.byteStride != 0 ? bv.byteStride : element;
    if (stride < element) parse_error(ctx.file, name + ": byteStride smaller than an element");
    if (bv.byteOffset > buffer.data.size() || bv.byteLength > buffer.data.size() - bv.byteOffset)
        parse_error(ctx.file, name + ": bufferView exceeds its buffer (" + std::to_string(buffer.data.size()) + " bytes)");
    // Every element must lie inside the view; counts are checked before multiplying (no overflow).
    const std::uint64_t available = bv.byteLength;
    if (acc.count > 0) {
        if (acc.byteOffset > available || acc.count - 1 > (available - acc.byteOffset) / stride ||
            acc.byteOffset + (acc.count - 1) * stride + element > available)
            parse_error(ctx.file, name + ": " + std::to_string(acc.count) + " elements exceed the bufferView (" +
                                      std::to_string(available) + " bytes)");
    }
    AccessorView view;
    view.data = buffer.data.data() + bv.byteOffset + acc.byteOffset;
    view.count = acc.count;
    view.stride = std::size_t(stride);
    view.component_type = acc.componentType;
    view.components = components;
    return view;
}

std::vector<float> read_floats(const AccessorView& view, int components, const std::string& what, const Context& ctx) {
    if (view.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || view.components != components)
        parse_error(ctx.file, what + ": expected float32 VEC" + std::to_string(components));
    std::vector<float> out(view.count * std::size_t(components));
    for (std::size_t i = 0; i < view.count; ++i)
        std::memcpy(&out[i * std::size_t(components)], view.data + i * view.stride, sizeof(float) * std::size_t(components));
    if constexpr (std::endian::native == std::endian::big)
        for (float& f : out) f = std::bit_cast<float>(__builtin_bswap32(std::bit_cast<std::uint32_t>(f)));
    return out;
}

std::vector<std::uint32_t> read_indices(const AccessorView& view, const std::string& what, const Context& ctx) {
    if (view.components != 1) parse_error(ctx.file, what + ": indices must be SCALAR");
    std::vector<std::uint32_t> out(view.count);
    for (std::size_t i = 0; i < view.count; ++i) {
        const unsigned char* p = view.data + i * view.stride;
        switch (view.component_type) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out[i] = p[0]; break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t v;
                std::memcpy(&v, p, 2);
                if constexpr (std::endian::native == std::endian::big) v = std::uint16_t((v >> 8) | (v << 8));
                out[i] = v;
                break;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                std::uint32_t v;
                std::memcpy(&v, p, 4);
                if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap32(v);
                out[i] = v;
                break;
            }
            default: parse_error(ctx.file, what + ": indices must be unsigned byte, short or int");
        }
    }
    return out;
}

Material convert_material(const tinygltf::Model& model, const tinygltf::Material& m, const Context& ctx) {
    Material out;
    out.name = m.name;
    const auto& pbr = m.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4) {
        out.diffuse = {float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2])};
        out.dissolve = float(pbr.baseColorFactor[3]);
    }
    out.metallic = float(pbr.metallicFactor);
    out.roughness = float(pbr.roughnessFactor);
    if (m.emissiveFactor.size() == 3)
        out.emission = {float(m.emissiveFactor[0]), float(m.emissiveFactor[1]), float(m.emissiveFactor[2])};
    auto strength = m.extensions.find("KHR_materials_emissive_strength");
    if (strength != m.extensions.end() && strength->second.Has("emissiveStrength"))
        out.emission *= float(strength->second.Get("emissiveStrength").GetNumberAsDouble());
    const int texture = pbr.baseColorTexture.index;
    if (texture >= 0 && std::size_t(texture) < model.textures.size()) {
        const int source = model.textures[std::size_t(texture)].source;
        if (source >= 0 && std::size_t(source) < model.images.size()) {
            const std::string& uri = model.images[std::size_t(source)].uri;
            if (!uri.empty() && !is_data_uri(uri))
                out.diffuse_texture = resolve_inside(ctx.scene_dir, ctx.scene_dir, url_decode(uri), ctx.file).string();
        }
    }
    return out;
}

void check_finite(const std::vector<double>& values, const std::string& what, const Context& ctx) {
    for (double v : values)
        if (!std::isfinite(v)) parse_error(ctx.file, what + " has a non-finite value");
}

/// Appends one primitive's triangles, in world space, as a Mesh.
void add_primitive(Scene& scene, const tinygltf::Model& model, const tinygltf::Mesh& gmesh, std::size_t mesh_index,
                   std::size_t prim_index, const Mat4& world, Context& ctx) {
    const tinygltf::Primitive& prim = gmesh.primitives[prim_index];
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
        return;  // points and lines hold no triangles
    const std::string what = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(prim_index);
    auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end()) parse_error(ctx.file, what + ": no POSITION attribute");
    std::vector<float> local = read_floats(view_accessor(model, position->second, what + " POSITION", ctx), 3,
                                           what + " POSITION", ctx);
    const std::size_t vertex_count = local.size() / 3;
    for (std::size_t v = 0; v < vertex_count; ++v)
        if (!std::isfinite(local[3 * v]) || !std::isfinite(local[3 * v + 1]) || !std::isfinite(local[3 * v + 2]))
            parse_error(ctx.file, what + ": vertex " + std::to_string(v) + " has a non-finite coordinate");

    std::vector<std::uint32_t> order;
    if (prim.indices >= 0) {
        order = read_indices(view_accessor(model, prim.indices, what + " indices", ctx), what + " indices", ctx);
        for (std::size_t i = 0; i < order.size(); ++i)
            if (order[i] >= vertex_count)
                parse_error(ctx.file, what + ": index " + std::to_string(order[i]) + " (element " + std::to_string(i) +
                                          ") out of range (" + std::to_string(vertex_count) + " vertices)");
    } else {
        order.resize(vertex_count);
        for (std::size_t i = 0; i < vertex_count; ++i) order[i] = std::uint32_t(i);
    }

    Mesh mesh;
    mesh.name = gmesh.name;
    mesh.positions.resize(local.size());
    for (std::size_t v = 0; v < vertex_count; ++v) {
        Vec3 p = transform_point(world, &local[3 * v]);
        if (!is_finite(p)) parse_error(ctx.file, what + ": vertex " + std::to_string(v) + " is non-finite after the node transform");
        mesh.positions[3 * v] = p.x, mesh.positions[3 * v + 1] = p.y, mesh.positions[3 * v + 2] = p.z;
    }
    auto normal = prim.attributes.find("NORMAL");
    if (normal != prim.attributes.end()) {
        std::vector<float> n = read_floats(view_accessor(model, normal->second, what + " NORMAL", ctx), 3, what + " NORMAL", ctx);
        if (n.size() == local.size()) {
            const Mat4 nm = normal_matrix(world);
            mesh.normals.resize(n.size());
            for (std::size_t v = 0; v < vertex_count; ++v) {
                Vec3 w = transform_direction(nm, n[3 * v], n[3 * v + 1], n[3 * v + 2]);
                const float len = length(w);
                if (len > 0 && std::isfinite(len)) w = w / len;
                mesh.normals[3 * v] = w.x, mesh.normals[3 * v + 1] = w.y, mesh.normals[3 * v + 2] = w.z;
            }
        }
    }
    auto uv = prim.attributes.find("TEXCOORD_0");
    if (uv != prim.attributes.end()) {
        AccessorView view = view_accessor(model, uv->second, what + " TEXCOORD_0", ctx);
        if (view.component_type == TINYGLTF_COMPONENT_TYPE_FLOAT && view.count == vertex_count)
            mesh.uvs = read_floats(view, 2, what + " TEXCOORD_0", ctx);
    }

    // Checked before expanding: a mesh instanced by many nodes multiplies its triangles.
    const std::size_t new_triangles = prim.mode == TINYGLTF_MODE_TRIANGLES ? order.size() / 3
                                      : order.size() >= 3                  ? order.size() - 2
                                                                           : 0;
    ctx.triangles += new_triangles;
    check_triangle_budget(ctx.file, ctx.triangles, ctx.limits);
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
        // The spec requires a multiple of 3; dropping the rest would load a different mesh.
        if (order.size() % 3 != 0)
            parse_error(ctx.file, what + ": " + std::to_string(order.size()) +
                                      " indices for TRIANGLES is not a multiple of 3");
        mesh.indices.assign(order.begin(), order.end());
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (std::size_t i = 2; i < order.size(); ++i) {  // alternate winding, glTF spec order
            if (i % 2 == 0) mesh.indices.insert(mesh.indices.end(), {order[i - 2], order[i - 1], order[i]});
            else mesh.indices.insert(mesh.indices.end(), {order[i - 1], order[i - 2], order[i]});
        }
    } else {
        for (std::size_t i = 2; i < order.size(); ++i)  // fan (v0, vi-1, vi)
            mesh.indices.insert(mesh.indices.end(), {order[0], order[i - 1], order[i]});
    }
    if (prim.material >= 0) {
        if (std::size_t(prim.material) >= scene.materials.size())
            parse_error(ctx.file, what + ": material " + std::to_string(prim.material) + " does not exist");
        mesh.material_ids.assign(mesh.triangle_count(), prim.material);
    }
    if (mesh.triangle_count() > 0) scene.meshes.push_back(std::move(mesh));
}

}  // namespace

Scene load_gltf(const std::string& path, bool binary, const ImportLimits& limits) {
    const std::string data = read_whole_file(path);
    if (data.empty()) parse_error(path, "empty file");
    if (data.size() > 0xFFFFFFFFull) parse_error(path, "file larger than 4 GiB");
    Context ctx;
    ctx.file = path;
    ctx.limits = limits;
    ctx.scene_dir = folder_of(path);
    {
        std::error_code ec;
        ctx.scene_root = fs::weakly_canonical(fs::absolute(ctx.scene_dir, ec), ec);
        if (ec) throw IoError(path + ": cannot resolve the scene folder");
    }
    const bool is_glb = data.size() >= 4 && data.compare(0, 4, "glTF") == 0;
    if (binary && !is_glb) parse_error(path, "not a GLB file (bad magic)");
    pre_check_json(is_glb ? glb_json(data, path) : std::string_view(data), ctx);

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skip_image, nullptr);
    loader.SetFsCallbacks({&fs_file_exists, &fs_expand, &fs_read, &fs_write, &ctx});
    tinygltf::Model model;
    std::string err, warn_text;
    const std::string base = ctx.scene_dir.string();
    bool ok = false;
    try {
        ok = is_glb ? loader.LoadBinaryFromMemory(&model, &err, &warn_text,
                                                  reinterpret_cast<const unsigned char*>(data.data()),
                                                  unsigned(data.size()), base)
                    : loader.LoadASCIIFromString(&model, &err, &warn_text, data.data(), unsigned(data.size()), base);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {  // whatever the library lets escape is still the file's fault
        parse_error(path, std::string("glTF: ") + e.what());
    }
    if (!ok) parse_error(path, "glTF: " + (err.empty() ? std::string("tinygltf failed") : err.substr(0, err.find('\n'))));

    // A required extension we cannot decode (Draco, meshopt, quantization...) would load as
    // garbage or nothing: refuse it by name.
    for (const std::string& ext : model.extensionsRequired)
        parse_error(path, "glTF: required extension '" + ext + "' is not supported");

    Scene scene;
    for (const tinygltf::Material& m : model.materials) scene.materials.push_back(convert_material(model, m, ctx));

    // Roots: the default scene, else scene 0, else every node nobody lists as a child.
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        int s = model.defaultScene >= 0 && std::size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
        roots = model.scenes[std::size_t(s)].nodes;
    } else {
        std::vector<bool> is_child(model.nodes.size(), false);
        for (const auto& node : model.nodes)
            for (int c : node.children)
                if (c >= 0 && std::size_t(c) < model.nodes.size()) is_child[std::size_t(c)] = true;
        for (std::size_t n = 0; n < model.nodes.size(); ++n)
            if (!is_child[n]) roots.push_back(int(n));
    }

    // Depth-first, pre-order, children in order, with an explicit stack (no input-driven
    // recursion). glTF node graphs are disjoint trees: a node reached twice is a cycle or a
    // shared child, both invalid, and rejecting them also bounds the work.
    std::vector<bool> visited(model.nodes.size(), false);
    struct Item {
        int node;
        Mat4 parent;
    };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, identity});
    while (!stack.empty()) {
        Item item = stack.back();
        stack.pop_back();
        if (item.node < 0 || std::size_t(item.node) >= model.nodes.size())
            parse_error(path, "node " + std::to_string(item.node) + " does not exist");
        if (visited[std::size_t(item.node)])
            parse_error(path, "node " + std::to_string(item.node) + " is reached twice (cycle or shared node in the node graph)");
        visited[std::size_t(item.node)] = true;
        const tinygltf::Node& node = model.nodes[std::size_t(item.node)];
        const std::string node_name = "node " + std::to_string(item.node);
        check_finite(node.matrix, node_name + " matrix", ctx);
        check_finite(node.translation, node_name + " translation", ctx);
        check_finite(node.rotation, node_name + " rotation", ctx);
        check_finite(node.scale, node_name + " scale", ctx);
        const Mat4 world = multiply(item.parent, local_matrix(node));

        if (node.mesh >= 0) {
            if (std::size_t(node.mesh) >= model.meshes.size()) parse_error(path, node_name + ": mesh " + std::to_string(node.mesh) + " does not exist");
            const tinygltf::Mesh& gmesh = model.meshes[std::size_t(node.mesh)];
            for (std::size_t p = 0; p < gmesh.primitives.size(); ++p)
                add_primitive(scene, model, gmesh, std::size_t(node.mesh), p, world, ctx);
        }
        if (node.camera >= 0 && !scene.camera) {
            if (std::size_t(node.camera) >= model.cameras.size()) parse_error(path, node_name + ": camera " + std::to_string(node.camera) + " does not exist");
            const tinygltf::Camera& cam = model.cameras[std::size_t(node.camera)];
            if (cam.type == "perspective") {
                Camera c;
                c.eye = transform_point(world, std::array<float, 3>{0, 0, 0}.data());
                Vec3 forward = transform_direction(world, 0, 0, -1), up = transform_direction(world, 0, 1, 0);
                if (length(forward) > 0 && length(up) > 0) {
                    c.target = c.eye + normalize(forward);
                    c.up = normalize(up);
                    c.fov_deg = float(cam.perspective.yfov * 180.0 / std::numbers::pi);
                    if (is_finite(c.eye) && is_finite(c.target) && is_finite(c.up) && std::isfinite(c.fov_deg))
                        scene.camera = c;
                }
            }
        }
        for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back({*it, world});
    }
    return scene;
}

}  // namespace boxwood::io_detail
