#pragma once
/// \file mesh.h
/// A triangle mesh stored as flat arrays.
#include <cstdint>
#include <string>
#include <vector>

#include "boxwood/core/vec3.h"

namespace boxwood {

/// Indexed triangle mesh. Arrays are flat: positions holds 3 floats per vertex, indices 3 per
/// triangle (already fan-triangulated, in file order). normals (3 per vertex) and uvs (2 per
/// vertex) are either empty or sized to the vertex count. material_ids is either empty (every
/// triangle uses material -1: the default) or holds one index into Scene::materials per triangle.
struct Mesh {
    std::string name;
    std::vector<float> positions;
    std::vector<std::uint32_t> indices;
    std::vector<float> normals;
    std::vector<float> uvs;
    std::vector<std::int32_t> material_ids;

    std::size_t vertex_count() const { return positions.size() / 3; }
    std::size_t triangle_count() const { return indices.size() / 3; }
    Vec3 position(std::uint32_t vertex) const {
        return {positions[3 * vertex], positions[3 * vertex + 1], positions[3 * vertex + 2]};
    }
};

}  // namespace boxwood
