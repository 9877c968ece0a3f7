// Every accelerator other than the BVH (which has its own, finer-grained suite) against brute
// force, ray by ray, on every case of accel_cases(): closest hit, any hit, counted hit. New
// structures are picked up from accel_names() automatically.
#include <gtest/gtest.h>

#include <string>

#include "accel_cases.h"
#include "boxwood/accel/accel.h"

namespace boxwood {
namespace {

std::vector<std::string> structures_to_check() {
    std::vector<std::string> names;
    for (const std::string& name : accel_names())
        if (name != "bvh" && name != "brute") names.push_back(name);  // brute is the reference
    return names;
}

class AccelVsBrute : public ::testing::TestWithParam<std::string> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(AccelVsBrute);  // until a structure besides bvh exists

TEST_P(AccelVsBrute, AgreesRayByRay) {
    for (TriangleTest test : {TriangleTest::watertight, TriangleTest::moller_trumbore}) {
        BuildOptions options;
        options.accel = GetParam();
        options.triangle_test = test;
        for (std::size_t ci = 0; ci < test::accel_cases().size(); ++ci) {
            const test::AccelCase& c = test::accel_cases()[ci];
            if (test == TriangleTest::moller_trumbore && (c.all_must_hit || c.watertight_only)) continue;  // not watertight
            SCOPED_TRACE(c.name + " " + to_string(test));
            auto accel = build_accel(c.triangles, options);
            const AccelStats stats = accel->stats();
            EXPECT_EQ(stats.accel, GetParam());
            EXPECT_EQ(stats.triangles, c.triangles.size());
            test::check_against_brute(*accel, ci, test);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(AllStructures, AccelVsBrute, ::testing::ValuesIn(structures_to_check()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace boxwood
