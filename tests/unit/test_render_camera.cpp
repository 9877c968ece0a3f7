// Cameras: thin-lens rays meet on the focal plane / sphere, the pinhole limit, the disk
// mapping, circles of confusion linear in the aperture, and bad parameters.
#include <gtest/gtest.h>

#include <cmath>

#include "boxwood/core/error.h"
#include "boxwood/render/camera/camera.h"
#include "boxwood/render/sampler/sampler.h"

namespace boxwood::render {
namespace {

CameraParams test_params(FocusSurface surface, float aperture = 0.2f) {
    CameraParams p;
    p.eye = {1, 2, 3};
    p.target = {0.5f, 1.5f, -2};
    p.up = {0, 1, 0};
    p.fov_deg = 50;
    p.aperture = aperture;
    p.focus_distance = 4.0f;
    p.focus_surface = surface;
    return p;
}

/// Distance from point q to the line of ray r.
float distance_to_ray(const Ray& r, Vec3 q) {
    const Vec3 d = normalize(r.dir);
    const Vec3 v = q - r.org;
    return length(v - d * dot(v, d));
}

TEST(Camera, ThinLensRaysOfOnePixelSampleMeetOnTheFocalSurface) {
    for (FocusSurface surface : {FocusSurface::plane, FocusSurface::sphere}) {
        const ThinLensCamera cam(test_params(surface), 64, 48);
        auto lens = make_sampler(SamplerKind::sobol, 64, 1);
        for (Vec2f film : {Vec2f{0.3f, 0.2f}, Vec2f{32.0f, 24.0f}, Vec2f{63.9f, 47.9f}, Vec2f{10.5f, 40.25f}}) {
            const Ray pin = cam.pinhole_ray(film.x, film.y);
            const Vec3 focus = surface == FocusSurface::plane
                                   ? pin.org + pin.dir * (4.0f / dot(pin.dir, cam.forward()))
                                   : pin.org + pin.dir * 4.0f;
            if (surface == FocusSurface::plane) {
                EXPECT_NEAR(dot(focus - cam.params().eye, cam.forward()), 4.0f, 1e-4f);
            } else {
                EXPECT_NEAR(length(focus - cam.params().eye), 4.0f, 1e-4f);
            }
            for (int i = 0; i < 64; ++i) {
                lens->start(0, 0, std::uint32_t(i));
                const Ray r = cam.generate_ray(film.x, film.y, lens->next_2d());
                EXPECT_NEAR(length(r.dir), 1.0f, 1e-5f);
                EXPECT_LE(length(r.org - cam.params().eye), 0.2f + 1e-5f);          // on the lens
                EXPECT_NEAR(dot(r.org - cam.params().eye, cam.forward()), 0.0f, 1e-5f);  // lens plane
                EXPECT_LT(distance_to_ray(r, focus), 2e-5f) << to_string(surface) << " sample " << i;
            }
        }
    }
}

TEST(Camera, ApertureZeroIsThePinhole) {
    const ThinLensCamera cam(test_params(FocusSurface::plane, 0.0f), 64, 48);
    for (Vec2f lens : {Vec2f{0.1f, 0.9f}, Vec2f{0.7f, 0.3f}}) {
        const Ray r = cam.generate_ray(12.5f, 7.5f, lens), p = cam.pinhole_ray(12.5f, 7.5f);
        EXPECT_EQ(r.org, cam.params().eye);
        EXPECT_EQ(r.dir, p.dir);
    }
    // The centre of the image looks at the target; row 0 is the top.
    const Ray centre = cam.pinhole_ray(32, 24);
    EXPECT_LT(length(centre.dir - normalize(cam.params().target - cam.params().eye)), 1e-5f);
    EXPECT_GT(cam.pinhole_ray(32, 0).dir.y, cam.pinhole_ray(32, 47).dir.y);
}

TEST(Camera, ConcentricDiskStaysInTheUnitDisk) {
    EXPECT_EQ(concentric_disk({0.5f, 0.5f}).x, 0.0f);
    auto s = make_sampler(SamplerKind::random, 1000, 2);
    for (int i = 0; i < 1000; ++i) {
        s->start(0, 0, std::uint32_t(i));
        const Vec2f d = concentric_disk(s->next_2d());
        EXPECT_LE(d.x * d.x + d.y * d.y, 1.0f + 1e-6f);
    }
    // Corners of the square go to the rim.
    const Vec2f c = concentric_disk({0.0f, 0.0f});
    EXPECT_NEAR(c.x * c.x + c.y * c.y, 1.0f, 1e-6f);
}

/// Diameter of the spread of one pixel sample's lens rays where they cross depth `depth`.
float circle_of_confusion(float aperture, float depth) {
    CameraParams p;
    p.eye = {0, 0, 0};
    p.target = {0, 0, -1};
    p.aperture = aperture;
    p.focus_distance = 5.0f;
    const ThinLensCamera cam(p, 32, 32);
    float lo = 1e30f, hi = -1e30f;
    for (int i = 0; i < 256; ++i) {
        const float phi = 2.0f * 3.14159265f * float(i) / 256.0f;
        // Points on the lens rim: u on the boundary of the unit square's disk image.
        const Vec2f u{0.5f + 0.5f * std::cos(phi), 0.5f + 0.5f * std::sin(phi)};
        const Vec2f rim{std::fabs(u.x - 0.5f) > std::fabs(u.y - 0.5f) ? (u.x > 0.5f ? 0.999999f : 0.0f) : u.x,
                        std::fabs(u.x - 0.5f) > std::fabs(u.y - 0.5f) ? u.y : (u.y > 0.5f ? 0.999999f : 0.0f)};
        const Ray r = cam.generate_ray(16.0f, 16.0f, rim);
        const float t = (depth - 0.0f) / -r.dir.z;  // plane z = -depth
        const float x = r.org.x + r.dir.x * t;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
    return hi - lo;
}

TEST(Camera, CircleOfConfusionGrowsLinearlyWithTheAperture) {
    for (float depth : {2.0f, 10.0f}) {
        const float c1 = circle_of_confusion(0.05f, depth), c2 = circle_of_confusion(0.1f, depth),
                    c4 = circle_of_confusion(0.2f, depth);
        EXPECT_GT(c1, 0.0f);
        EXPECT_NEAR(c2 / c1, 2.0f, 1e-3f);
        EXPECT_NEAR(c4 / c1, 4.0f, 1e-3f);
        // Thin-lens geometry: diameter = 2 * aperture * |depth - F| / F.
        EXPECT_NEAR(c4, 2.0f * 0.2f * std::fabs(depth - 5.0f) / 5.0f, 2e-3f);
    }
    EXPECT_LT(circle_of_confusion(0.2f, 5.0f), 1e-5f);  // on the focal plane: sharp
}

TEST(Camera, BadParametersNameTheOption) {
    const auto message = [](CameraParams p) {
        try {
            p.validate();
        } catch (const InvalidArgument& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    CameraParams p = test_params(FocusSurface::plane);
    p.fov_deg = 0;
    EXPECT_EQ(message(p).rfind("--fov 0", 0), 0u) << message(p);
    p.fov_deg = 180;
    EXPECT_EQ(message(p).rfind("--fov 180", 0), 0u);
    p = test_params(FocusSurface::plane, -1.0f);
    EXPECT_EQ(message(p).rfind("--aperture -1", 0), 0u);
    p = test_params(FocusSurface::plane);
    p.focus_distance = -2;
    EXPECT_EQ(message(p).rfind("--focus-distance -2", 0), 0u);
    p = test_params(FocusSurface::plane);
    p.up = p.target - p.eye;
    EXPECT_EQ(message(p).rfind("--up", 0), 0u);
    EXPECT_NE(message(p).find("parallel"), std::string::npos);
    EXPECT_THROW(parse_focus_surface("cylinder"), InvalidArgument);
}

}  // namespace
}  // namespace boxwood::render
