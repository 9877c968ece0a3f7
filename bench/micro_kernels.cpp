// micro_kernels: Google Benchmark kernels for the BVH's inner loops, to profile them alone:
// the slab test, both ray-triangle tests, one inner-node traversal step (two child box tests and
// the order decision) and one leaf of four triangles, plus a whole closest-hit query for scale.
// Inputs are fixed-seed random boxes, triangles and rays, cycled through 1024 entries so the
// data stays in L1 and the branch pattern is not one repeated case.
//   build/bin/micro_kernels [--benchmark_filter=REGEX] [--benchmark_min_time=0.2]
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "boxwood/accel/accel.h"
#include "boxwood/accel/bvh/bvh.h"
#include "boxwood/geometry/procedural.h"
#include "traverse/ray_box.h"
#include "traverse/traverse.h"

using namespace boxwood;

namespace {

constexpr std::size_t set_size = 1024;  // power of two: index with & (set_size - 1)

struct Inputs {
    std::vector<Ray> rays;
    std::vector<bvh::RayBoxPrecomp> box_rays;
    std::vector<WatertightRay> watertight_rays;
    BvhNodeArray nodes;  ///< set_size sibling pairs: nodes[2i], nodes[2i+1]
    std::vector<Triangle> triangles;
    std::vector<std::uint32_t> prim_ids;
};

/// Rays from points around the unit cube towards random points inside it, boxes and triangles
/// inside it: roughly half the tests hit.
const Inputs& inputs() {
    static const Inputs in = [] {
        Inputs in;
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        auto point = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
        for (std::size_t i = 0; i < set_size; ++i) {
            const Vec3 from = point() * 4.0f - Vec3{1.5f, 1.5f, 1.5f};
            Ray r{from, 0.0f, normalize(point() - from), infinity};
            in.rays.push_back(r);
            in.box_rays.emplace_back(r);
            in.watertight_rays.emplace_back(r);
        }
        for (std::size_t i = 0; i < 2 * set_size; ++i) {
            const Vec3 a = point(), b = point();
            BvhNode n{};
            for (int k = 0; k < 3; ++k) {
                n.lo[k] = std::min(a[k], b[k]);
                n.hi[k] = std::max(a[k], b[k]);
            }
            n.bits = BvhNode::inner_bits(0, 0, true);
            in.nodes.push_back(n);
        }
        for (std::size_t i = 0; i < set_size; ++i) {
            const Vec3 c = point();
            auto corner = [&] { return c + (point() - Vec3{0.5f, 0.5f, 0.5f}) * 0.6f; };
            in.triangles.push_back({corner(), corner(), corner()});
            in.prim_ids.push_back(std::uint32_t(i));
        }
        return in;
    }();
    return in;
}

void BM_SlabTest(benchmark::State& state) {
    const Inputs& in = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        float t_entry;
        const bool hit = bvh::intersect_box(in.nodes[i & (set_size - 1)], in.box_rays[(i * 7) & (set_size - 1)], 0.0f,
                                            infinity, t_entry);
        benchmark::DoNotOptimize(hit);
        benchmark::DoNotOptimize(t_entry);
        ++i;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SlabTest);

void BM_SlabTestPrecompute(benchmark::State& state) {
    // Per-ray setup alone (reciprocals, octant, plane offsets): paid once per ray.
    const Inputs& in = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        bvh::RayBoxPrecomp r(in.rays[i++ & (set_size - 1)]);
        benchmark::DoNotOptimize(r);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SlabTestPrecompute);

void BM_TriangleWatertight(benchmark::State& state) {
    const Inputs& in = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t r = (i * 7) & (set_size - 1);
        TriangleHit h;
        const bool hit = intersect_watertight(in.rays[r], in.watertight_rays[r], in.triangles[i & (set_size - 1)],
                                              infinity, h);
        benchmark::DoNotOptimize(hit);
        benchmark::DoNotOptimize(h);
        ++i;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TriangleWatertight);

void BM_TriangleMollerTrumbore(benchmark::State& state) {
    const Inputs& in = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        TriangleHit h;
        const bool hit = intersect_moller_trumbore(in.rays[(i * 7) & (set_size - 1)], in.triangles[i & (set_size - 1)],
                                                   infinity, h);
        benchmark::DoNotOptimize(hit);
        benchmark::DoNotOptimize(h);
        ++i;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TriangleMollerTrumbore);

template <TraversalOrder Order>
void BM_TraversalStep(benchmark::State& state) {
    // What traverse_iterative does at an inner node: test both children, pick the first.
    const Inputs& in = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t pair = 2 * (i & (set_size - 1));
        const bvh::RayBoxPrecomp& r = in.box_rays[(i * 7) & (set_size - 1)];
        float ta, tb;
        const bool hit_a = bvh::intersect_box(in.nodes[pair], r, 0.0f, infinity, ta);
        const bool hit_b = bvh::intersect_box(in.nodes[pair + 1], r, 0.0f, infinity, tb);
        const bool a_first = bvh::first_child_first<Order>(in.nodes[pair], r, ta, tb);
        benchmark::DoNotOptimize(hit_a);
        benchmark::DoNotOptimize(hit_b);
        benchmark::DoNotOptimize(a_first);
        ++i;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TraversalStep<TraversalOrder::distance>)->Name("BM_TraversalStep/distance");
BENCHMARK(BM_TraversalStep<TraversalOrder::split_axis_sign>)->Name("BM_TraversalStep/split-axis-sign");
BENCHMARK(BM_TraversalStep<TraversalOrder::centroid_axis>)->Name("BM_TraversalStep/centroid-axis");

template <TriangleTest Test>
void BM_Leaf4(benchmark::State& state) {
    // A leaf of four triangles (the default leaf size), closest hit.
    const Inputs& in = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        const Ray& ray = in.rays[(i * 7) & (set_size - 1)];
        const TriangleTester<Test> tester(ray);
        float best_t = infinity;
        Hit hit;
        bvh::intersect_triangles<Test, false>(in.triangles.data(), in.prim_ids.data(),
                                              std::uint32_t(4 * (i & (set_size / 4 - 1))), 4, ray, tester, best_t, hit);
        benchmark::DoNotOptimize(hit);
        ++i;
    }
    state.SetItemsProcessed(4 * state.iterations());
}
BENCHMARK(BM_Leaf4<TriangleTest::watertight>)->Name("BM_Leaf4/watertight");
BENCHMARK(BM_Leaf4<TriangleTest::moller_trumbore>)->Name("BM_Leaf4/moller-trumbore");

void BM_BvhIntersectBuiltIn(benchmark::State& state) {
    // A whole closest-hit query through the public interface, on the built-in scene (~20k
    // triangles), rays from outside towards its centre: context for the kernels above.
    static const std::vector<Triangle> tris = make_builtin_scene().triangles();
    BuildOptions o;
    o.threads = 1;
    static const std::unique_ptr<Accel> accel = build_accel(tris, o);
    BBox bounds;
    for (const Triangle& t : tris) bounds.extend(t.p0).extend(t.p1).extend(t.p2);
    std::vector<Ray> rays;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    const Vec3 c = bounds.center(), e = bounds.extent();
    for (std::size_t k = 0; k < set_size; ++k) {
        const Vec3 target = c + Vec3{u(rng) * e.x, u(rng) * e.y, u(rng) * e.z};
        const Vec3 eye = c + Vec3{0.0f, 0.5f * e.y, 1.5f * length(e)};
        rays.push_back({eye, 0.0f, normalize(target - eye), infinity});
    }
    std::size_t i = 0;
    for (auto _ : state) benchmark::DoNotOptimize(accel->intersect(rays[i++ & (set_size - 1)]));
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BvhIntersectBuiltIn);

}  // namespace

BENCHMARK_MAIN();
