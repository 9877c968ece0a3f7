// Every BVH builder x order policy x kernel, closest hit and any hit, against brute force,
// ray by ray, on a real scan and on synthetic hostile scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <tuple>

#include "boxwood/accel/brute_force.h"
#include "boxwood/accel/bvh/bvh.h"
#include "accel_cases.h"
#include "bvh_checks.h"

namespace boxwood {
namespace {

using test::check_structure;

const std::vector<test::AccelCase>& cases() { return test::accel_cases(); }

using Config = std::tuple<std::string, TraversalOrder, TraversalKernel>;

class BvhVsBrute : public ::testing::TestWithParam<Config> {};

/// Returns true when the BVH references some triangle from more than one leaf (sbvh).
bool check_case(std::size_t ci, const BuildOptions& options) {
    const test::AccelCase& c = cases()[ci];
    Bvh bvh(c.triangles, options);
    check_structure(bvh, c.triangles, options.leaf_size, test::is_sah_builder(options.builder));
    test::check_against_brute(bvh, ci, options.triangle_test);
    return bvh.stats().references > bvh.stats().triangles - bvh.stats().degenerate;
}

TEST_P(BvhVsBrute, AgreesRayByRay) {
    auto [builder, order, kernel] = GetParam();
    int duplicating = 0;  // cases where the sbvh's spatial splits duplicated references
    for (int leaf_size : {1, 4}) {
        BuildOptions options;
        options.builder = builder;
        options.order = order;
        options.kernel = kernel;
        options.leaf_size = leaf_size;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            // Under sanitizers the sbvh build of a real scan takes seconds: one order and
            // kernel there; the other orders and kernels run sbvh on every synthetic case.
            if (test::sanitized_build && cases()[ci].real_scan && builder == std::string("sbvh") &&
                !(order == TraversalOrder::distance && kernel == TraversalKernel::iterative))
                continue;
            SCOPED_TRACE(cases()[ci].name + " leaf_size " + std::to_string(leaf_size));
            duplicating += check_case(ci, options);
        }
    }
    // The comparison must cover split references, not only trees an object split would make.
    if (builder == std::string("sbvh")) {
        EXPECT_GE(duplicating, int(cases().size()) / 2);  // 17 of 2 x 19 when written
    }
}

INSTANTIATE_TEST_SUITE_P(
    AllConfigs, BvhVsBrute,
    ::testing::Combine(::testing::Values("median-alternate", "median-longest", "sweep-sah", "binned-sah", "sbvh"),
                       ::testing::Values(TraversalOrder::distance, TraversalOrder::split_axis_sign,
                                         TraversalOrder::centroid_axis),
                       ::testing::Values(TraversalKernel::iterative, TraversalKernel::recursive)),
    [](const auto& info) {
        std::string name = std::get<0>(info.param) + "_" + to_string(std::get<1>(info.param)) + "_" +
                           to_string(std::get<2>(info.param));
        for (char& ch : name)
            if (ch == '-') ch = '_';
        return name;
    });

TEST(BvhVsBruteMollerTrumbore, AgreesOnSoupAndBunny) {
    for (const char* builder : {"binned-sah", "median-longest"}) {
        BuildOptions options;
        options.builder = builder;
        options.triangle_test = TriangleTest::moller_trumbore;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            if (cases()[ci].all_must_hit || cases()[ci].watertight_only) continue;  // Moller-Trumbore is not watertight
            SCOPED_TRACE(cases()[ci].name + std::string(" ") + builder);
            check_case(ci, options);
        }
    }
}

TEST(BvhVsBrute, BinnedSahBinCountsAgree) {
    for (int bins : {2, 8, 256}) {
        BuildOptions options;
        options.bins = bins;
        for (std::size_t ci = 0; ci < cases().size(); ++ci) {
            SCOPED_TRACE(cases()[ci].name + " bins " + std::to_string(bins));
            check_case(ci, options);
        }
    }
}

}  // namespace
}  // namespace boxwood
