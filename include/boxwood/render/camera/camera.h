#pragma once
/// \file camera.h
/// Pinhole and thin-lens cameras. A thin lens of radius 0 is the pinhole camera.
#include <cstdint>
#include <string>

#include "boxwood/core/ray.h"
#include "boxwood/core/bbox.h"
#include "boxwood/core/vec3.h"
#include "boxwood/geometry/scene.h"
#include "boxwood/render/sampler/sampler.h"

namespace boxwood::render {

/// Where the thin lens focuses.
enum class FocusSurface : std::uint8_t {
    plane,   ///< the plane at focus_distance along the optical axis (a real thin lens)
    sphere,  ///< the points at focus_distance from the lens centre along each primary ray
};
FocusSurface parse_focus_surface(const std::string& name);  ///< plane|sphere; InvalidArgument otherwise
std::string to_string(FocusSurface surface);

/// Everything that places a camera. Units are world units; fov_deg is the vertical field of view.
struct CameraParams {
    Vec3 eye{0, 0, 1};
    Vec3 target{0, 0, 0};
    Vec3 up{0, 1, 0};
    float fov_deg = 40.0f;
    float aperture = 0.0f;        ///< lens radius; 0 = pinhole
    float focus_distance = 0.0f;  ///< 0 = |target - eye|
    FocusSurface focus_surface = FocusSurface::plane;

    /// Throws InvalidArgument naming the option (--fov, --aperture, --focus-distance, --up, --eye)
    /// and the value when out of range: fov outside (0, 180), negative or non-finite aperture or
    /// focus distance, eye == target, up parallel to the view direction.
    void validate() const;
};

/// The default camera for a scene without one: frames the whole bounding box `bounds` from
/// slightly above, looking down the -z axis, for a vertical field of view `fov_deg` and an
/// image aspect (width / height). An empty box gives eye (0,0,1) looking at the origin.
Camera frame_bounds(const BBox& bounds, float fov_deg, float aspect);

/// Maps [0,1)^2 onto the unit disk with Shirley and Chiu's concentric (low-distortion) mapping.
Vec2f concentric_disk(Vec2f u);

/// A thin-lens camera for an image of width x height pixels (row 0 at the top).
class ThinLensCamera {
public:
    ThinLensCamera(const CameraParams& params, int width, int height);

    /// The primary ray through film position (px, py) in pixel units (pixel (x, y) covers
    /// [x, x+1) x [y, y+1)), leaving the lens at concentric_disk(lens). Unit direction, so t is
    /// a distance; tmin = 0.
    Ray generate_ray(float px, float py, Vec2f lens) const {
        if (params_.aperture <= 0.0f) return pinhole_ray(px, py);  // inline: the per-sample fast path
        return thin_lens_ray(px, py, lens);
    }
    /// The pinhole ray (lens centre) through film position (px, py).
    Ray pinhole_ray(float px, float py) const {
        const float sx = (2.0f * px * inv_width_ - 1.0f) * half_width_;
        const float sy = (1.0f - 2.0f * py * inv_height_) * half_height_;  // row 0 at the top
        Ray ray;
        ray.org = params_.eye;
        ray.dir = normalize(forward_ + right_ * sx + up_ * sy);
        return ray;
    }

    const CameraParams& params() const { return params_; }
    float focus_distance() const { return focus_distance_; }
    Vec3 forward() const { return forward_; }

private:
    Ray thin_lens_ray(float px, float py, Vec2f lens) const;

    CameraParams params_;
    float focus_distance_;
    Vec3 forward_, right_, up_;  ///< orthonormal camera frame
    float half_height_, half_width_;  ///< image plane extent at distance 1
    float inv_width_, inv_height_;
};

}  // namespace boxwood::render
