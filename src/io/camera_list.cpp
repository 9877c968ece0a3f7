#include "boxwood/io/camera_list.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "boxwood/core/error.h"
#include "io_util.h"

namespace boxwood {

namespace {

namespace fs = std::filesystem;

Vec3 finite_vec3(const nlohmann::json& entry, const char* key, const std::string& where) {
    const nlohmann::json& j = entry.at(key);
    if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
        throw ParseError(where + ": " + key + ": expected an array of 3 numbers");
    const Vec3 v{j[0].get<float>(), j[1].get<float>(), j[2].get<float>()};
    if (!is_finite(v)) throw ParseError(where + ": " + key + ": not finite (or beyond float range)");
    return v;
}

Camera parse_entry(const nlohmann::json& entry, const std::string& where) {
    Camera c;
    for (const char* key : {"eye", "target"})
        if (!entry.contains(key)) throw ParseError(where + ": no '" + key + "'");
    c.eye = finite_vec3(entry, "eye", where);
    c.target = finite_vec3(entry, "target", where);
    if (entry.contains("up")) c.up = finite_vec3(entry, "up", where);
    if (entry.contains("fov_deg")) {
        const nlohmann::json& f = entry.at("fov_deg");
        if (!f.is_number()) throw ParseError(where + ": fov_deg: expected a number");
        c.fov_deg = f.get<float>();
        if (!(c.fov_deg > 0.0f && c.fov_deg < 180.0f))
            throw ParseError(where + ": fov_deg " + std::to_string(c.fov_deg) + " is outside (0, 180)");
    }
    if (c.eye == c.target) throw ParseError(where + ": eye and target are the same point");
    if (c.up == Vec3{0, 0, 0}) throw ParseError(where + ": up is the zero vector");
    return c;
}

}  // namespace

std::optional<ListedCamera> find_listed_camera(const std::string& scene_path, const std::string& cameras_file) {
    std::vector<fs::path> lists;
    if (!cameras_file.empty()) {
        lists.push_back(cameras_file);
    } else if (!scene_path.empty()) {
        const fs::path dir = fs::absolute(scene_path).parent_path();
        lists.push_back(dir / "cameras.json");
        lists.push_back(dir.parent_path() / "cameras.json");
    }
    std::error_code ec;
    const fs::path scene = scene_path.empty() ? fs::path() : fs::weakly_canonical(scene_path, ec);
    for (const fs::path& list : lists) {
        if (cameras_file.empty() && !fs::is_regular_file(list, ec)) continue;
        const std::string text = io_detail::read_whole_file(list.string());  // IoError if unreadable
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(text);
        } catch (const nlohmann::json::exception& e) {
            throw ParseError(list.string() + ": not valid JSON: " + io_detail::one_line(e.what()));
        }
        if (!j.is_object()) throw ParseError(list.string() + ": expected a JSON object of cameras");
        for (const auto& [key, entry] : j.items()) {
            if (!entry.is_object() || !entry.contains("file") || !entry["file"].is_string()) continue;
            const fs::path listed = fs::weakly_canonical(list.parent_path() / entry["file"].get<std::string>(), ec);
            if (ec || scene.empty() || listed != scene) continue;
            const std::string where = list.string() + ": entry '" + io_detail::one_line(key) + "'";
            return ListedCamera{parse_entry(entry, where), list.string(), key};
        }
    }
    return std::nullopt;
}

}  // namespace boxwood
