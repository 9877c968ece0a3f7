#include "boxwood/render/camera/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "boxwood/core/error.h"

namespace boxwood::render {

namespace {
std::string show(float v) {
    std::ostringstream s;
    s << v;
    return s.str();
}
std::string show(Vec3 v) { return show(v.x) + "," + show(v.y) + "," + show(v.z); }
}  // namespace

FocusSurface parse_focus_surface(const std::string& name) {
    if (name == "plane") return FocusSurface::plane;
    if (name == "sphere") return FocusSurface::sphere;
    throw InvalidArgument("--focus-surface " + name + ": unknown focus surface (expected plane, sphere)");
}

std::string to_string(FocusSurface surface) { return surface == FocusSurface::plane ? "plane" : "sphere"; }

void CameraParams::validate() const {
    if (!is_finite(eye)) throw InvalidArgument("--eye " + show(eye) + ": not a finite point");
    if (!is_finite(target)) throw InvalidArgument("--target " + show(target) + ": not a finite point");
    if (!is_finite(up) || up == Vec3{0, 0, 0}) throw InvalidArgument("--up " + show(up) + ": not a usable direction");
    if (!(fov_deg > 0.0f && fov_deg < 180.0f))
        throw InvalidArgument("--fov " + show(fov_deg) + ": must lie in (0, 180) degrees");
    if (!(aperture >= 0.0f) || !std::isfinite(aperture))
        throw InvalidArgument("--aperture " + show(aperture) + ": must be a finite lens radius >= 0");
    if (!(focus_distance >= 0.0f) || !std::isfinite(focus_distance))
        throw InvalidArgument("--focus-distance " + show(focus_distance) + ": must be finite and > 0");
    const Vec3 view = target - eye;
    if (dot(view, view) == 0.0f)
        throw InvalidArgument("--eye " + show(eye) + " --target " + show(target) + ": eye and target coincide");
    const Vec3 f = normalize(view), u = normalize(up);
    if (length(cross(f, u)) < 1e-6f)
        throw InvalidArgument("--up " + show(up) + ": parallel to the view direction " + show(f));
}

Vec2f concentric_disk(Vec2f u) {
    // Shirley & Chiu 1997: squares to concentric rings, wedges to wedges.
    const float a = 2.0f * u.x - 1.0f, b = 2.0f * u.y - 1.0f;
    if (a == 0.0f && b == 0.0f) return {0.0f, 0.0f};
    constexpr float quarter_pi = std::numbers::pi_v<float> / 4.0f;
    float r, phi;
    if (std::fabs(a) > std::fabs(b)) {
        r = a;
        phi = quarter_pi * (b / a);
    } else {
        r = b;
        phi = 2.0f * quarter_pi - quarter_pi * (a / b);
    }
    return {r * std::cos(phi), r * std::sin(phi)};
}

ThinLensCamera::ThinLensCamera(const CameraParams& params, int width, int height) : params_(params) {
    params_.validate();
    forward_ = normalize(params.target - params.eye);
    right_ = normalize(cross(forward_, normalize(params.up)));
    up_ = cross(right_, forward_);
    focus_distance_ = params.focus_distance > 0.0f ? params.focus_distance : length(params.target - params.eye);
    half_height_ = std::tan(params.fov_deg * std::numbers::pi_v<float> / 360.0f);
    half_width_ = half_height_ * float(width) / float(height);
    inv_width_ = 1.0f / float(width);
    inv_height_ = 1.0f / float(height);
}

Ray ThinLensCamera::thin_lens_ray(float px, float py, Vec2f lens) const {
    Ray ray = pinhole_ray(px, py);
    // The point this pixel sample keeps sharp: on the focal plane (distance along the axis)
    // or on the focal sphere (distance along the ray).
    const float t_focus = params_.focus_surface == FocusSurface::plane ? focus_distance_ / dot(ray.dir, forward_)
                                                                       : focus_distance_;
    const Vec3 focus = ray.org + ray.dir * t_focus;
    const Vec2f disk = concentric_disk(lens);
    ray.org = params_.eye + (right_ * disk.x + up_ * disk.y) * params_.aperture;
    ray.dir = normalize(focus - ray.org);
    return ray;
}

Camera frame_bounds(const BBox& b, float fov_deg, float aspect) {
    Camera c;
    c.fov_deg = fov_deg;
    if (b.is_empty()) {
        c.eye = {0, 0, 1};
        c.target = {0, 0, 0};
        return c;
    }
    const Vec3 center = b.center();
    const float radius = std::max(0.5f * length(b.extent()), 1e-6f);
    const float half = float(std::min(fov_deg, fov_deg * aspect)) * 3.14159265f / 360.0f;
    const float distance = radius / std::sin(half) * 1.05f;
    c.target = center;
    c.eye = center + normalize(Vec3{0.0f, 0.35f, 1.0f}) * distance;
    return c;
}

}  // namespace boxwood::render
