// The bench's check before timing (bench/harness/checking.h): a row whose triangle test is not
// watertight is forgiven a mismatch that brute force with Moller-Trumbore gives too, and nothing
// else: a hit lost or a wrong primitive stays wrong, with that second look or without it.
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "boxwood/accel/brute_force.h"
#include "checking.h"
#include "grazing_case.h"

namespace boxwood::bench {
namespace {

/// A row that answers with `answer` (any hit: whether it hits).
struct FakeSystem final : System {
    std::function<Hit(const Ray&)> answer;
    void trace(const Workload&, std::size_t, std::size_t, PassOutput) const override {}
    Hit intersect_one(const Ray& ray) const override { return answer(ray); }
    bool occluded_one(const Ray& ray) const override { return answer(ray).is_hit(); }
};

// Triangle 0 and ray 0: the grazing case (grazing_case.h), where Moller-Trumbore hits and the
// watertight test misses. Triangle 1: a plain one, hit straight through its middle by ray 1.
const std::vector<Triangle> triangles = {
    test::grazed_triangle,
    {{-1.0f, -1.0f, 10.0f}, {1.0f, -1.0f, 10.0f}, {0.0f, 1.0f, 10.0f}},
};
const std::vector<Ray> rays = {
    test::grazing_ray,
    {{0.0f, -0.2f, 0.0f}, 0.0f, {0.0f, 0.0f, 1.0f}, 100.0f},
};

TEST(BenchCheck, OwnTestForgivesItsRoundingButNotALostHit) {
    const BruteForce watertight(triangles, TriangleTest::watertight);
    const BruteForce moller(triangles, TriangleTest::moller_trumbore);
    // The premise: the two tests disagree on ray 0 and agree on ray 1.
    ASSERT_FALSE(watertight.intersect(rays[0]).is_hit());
    ASSERT_TRUE(moller.intersect(rays[0]).is_hit());
    ASSERT_EQ(watertight.intersect(rays[1]).prim, 1u);
    ASSERT_EQ(moller.intersect(rays[1]).prim, 1u);

    FakeSystem as_moller, lost_hit, wrong_prim;
    as_moller.triangle_test = lost_hit.triangle_test = wrong_prim.triangle_test = "moller-trumbore";
    as_moller.answer = [&](const Ray& r) { return moller.intersect(r); };
    lost_hit.answer = [&](const Ray& r) { return r.org.y == -0.2f ? Hit{} : moller.intersect(r); };
    wrong_prim.answer = [&](const Ray& r) {
        Hit h = moller.intersect(r);
        if (r.org.y == -0.2f) h.prim = 0, h.t *= 1.5f;  // a farther hit on another triangle
        return h;
    };
    for (bool any_hit : {false, true}) {
        SCOPED_TRACE(any_hit ? "any hit" : "closest hit");
        const Workload w{"file", any_hit, rays};
        const Reference ref = make_reference(watertight, w, rays.size());
        ASSERT_EQ(ref.indices.size(), 2u);

        const CheckResult strict = check_against(as_moller, w, ref);
        EXPECT_EQ(strict.wrong, 1u);  // without the second look, the rounding counts as wrong
        const CheckResult forgiven = check_against(as_moller, w, ref, &moller);
        EXPECT_EQ(forgiven.agree, 1u);
        EXPECT_EQ(forgiven.tolerated, 1u);
        EXPECT_EQ(forgiven.wrong, 0u);

        const CheckResult lost = check_against(lost_hit, w, ref, &moller);
        EXPECT_EQ(lost.wrong, 1u);
        EXPECT_EQ(lost.tolerated, 1u);
        if (!any_hit) {  // an occluder is an occluder, whichever triangle it is
            const CheckResult other = check_against(wrong_prim, w, ref, &moller);
            EXPECT_EQ(other.wrong, 1u);
        }
    }
}

}  // namespace
}  // namespace boxwood::bench
