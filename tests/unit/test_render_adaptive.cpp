// Adaptive sampling (RenderOptions::target_error): every pixel that stopped before max_spp meets
// the target, the counts are first-batch doublings, determinism across thread counts, a loose
// target reproduces the fixed-count image (sobol), and the option checks.
#include <gtest/gtest.h>

#include <cmath>

#include "boxwood/core/error.h"
#include "boxwood/geometry/default_scene.h"
#include "boxwood/render/renderer.h"

namespace boxwood::render {
namespace {

struct Setup {
    RenderScene scene;
    CameraParams camera;
};

const Setup& built_in() {
    static const Setup s = [] {
        const Scene scene = make_default_render_scene();
        Setup out{RenderScene::build(scene, BuildOptions{}, MaterialMapping::mtl, {1, 1, 1}), {}};
        out.camera.eye = scene.camera->eye;
        out.camera.target = scene.camera->target;
        out.camera.up = scene.camera->up;
        out.camera.fov_deg = scene.camera->fov_deg;
        return out;
    }();
    return s;
}

Film run(RenderOptions o) {
    const Setup& s = built_in();
    const ThinLensCamera cam(s.camera, o.width, o.height);
    IntegratorParams ip;
    ip.kind = IntegratorKind::ao;
    const auto integrator = make_integrator(s.scene, ip);
    return render(s.scene, cam, *integrator, o);
}

RenderOptions adaptive_options(SamplerKind sampler, double target) {
    RenderOptions o;
    o.width = 20;
    o.height = 14;
    o.spp = 4;
    o.max_spp = 64;
    o.sampler = sampler;
    o.target_error = target;
    o.variance = true;
    return o;
}

TEST(RenderAdaptive, PixelsThatStopEarlyMeetTheTarget) {
    for (SamplerKind sampler : {SamplerKind::random, SamplerKind::halton, SamplerKind::sobol, SamplerKind::r2}) {
        const double target = 0.05;
        const Film f = run(adaptive_options(sampler, target));
        ASSERT_EQ(f.spp_map.size(), 20u * 14u);
        int early = 0, capped = 0;
        for (std::size_t p = 0; p < f.spp_map.size(); ++p) {
            const float n = f.spp_map[p];
            ASSERT_TRUE(n == 4 || n == 8 || n == 16 || n == 32 || n == 64) << n;
            // film.variance is the sample variance over n: the squared standard error.
            if (n < 64) {
                ++early;
                EXPECT_LE(std::sqrt(f.variance[p]), target * (1 + 1e-5)) << to_string(sampler) << " pixel " << p;
            } else {
                ++capped;
            }
        }
        EXPECT_GT(early, 0) << to_string(sampler);
        EXPECT_GT(capped, 0) << to_string(sampler);
    }
}

TEST(RenderAdaptive, PixelsThatStopAtTheFirstBatchAreRight) {
    // ao is binary per sample: a pixel whose first 4 samples agree by chance must not stop on
    // its own zero variance (the neighbourhood rule). Compare with a 1024-spp render.
    RenderOptions o = adaptive_options(SamplerKind::sobol, 0.05);
    const Film f = run(o);
    o.target_error = 0;
    o.spp = 1024;
    const Film reference = run(o);
    int first_batch = 0;
    for (std::size_t p = 0; p < f.spp_map.size(); ++p) {
        if (f.spp_map[p] != 4.0f) continue;
        ++first_batch;
        EXPECT_NEAR(f.rgb[3 * p], reference.rgb[3 * p], 0.2) << "pixel " << p;
    }
    EXPECT_GT(first_batch, 10);
}

TEST(RenderAdaptive, SameImageAtAnyThreadCount) {
    RenderOptions o = adaptive_options(SamplerKind::sobol, 0.03);
    o.threads = 1;
    const Film a = run(o);
    o.threads = 2;
    const Film b = run(o);
    EXPECT_EQ(a.rgb, b.rgb);
    EXPECT_EQ(a.spp_map, b.spp_map);
}

TEST(RenderAdaptive, LooseTargetIsTheFixedCountImage) {
    // Sobol's points do not depend on the sampler's total count, so a target every pixel meets
    // after the first batch gives exactly the 4-spp image.
    RenderOptions o = adaptive_options(SamplerKind::sobol, 1e9);
    const Film adaptive = run(o);
    o.target_error = 0;
    const Film fixed = run(o);
    EXPECT_EQ(adaptive.rgb, fixed.rgb);
    EXPECT_TRUE(fixed.spp_map.empty());
    for (float n : adaptive.spp_map) EXPECT_EQ(n, 4.0f);
}

TEST(RenderAdaptive, OptionChecks) {
    RenderOptions o = adaptive_options(SamplerKind::sobol, 0.1);
    EXPECT_NO_THROW(o.validate());
    o.target_error = -1;
    EXPECT_THROW(o.validate(), InvalidArgument);
    o.target_error = std::nan("");
    EXPECT_THROW(o.validate(), InvalidArgument);
    o = adaptive_options(SamplerKind::stratified, 0.1);
    EXPECT_THROW(o.validate(), InvalidArgument);
    o = adaptive_options(SamplerKind::sobol, 0.1);
    o.max_spp = 2;
    EXPECT_THROW(o.validate(), InvalidArgument);
}

}  // namespace
}  // namespace boxwood::render
