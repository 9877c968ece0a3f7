#include "boxwood/accel/bvh/bvh.h"

#include <chrono>
#include <functional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include "build_binary.h"
#include "builders/build_tree.h"
#include "flatten.h"
#include "traverse/traverse.h"

namespace boxwood {

namespace {

using bvh::ClosestHitState;

template <TraversalKernel Kernel, TraversalOrder Order, TriangleTest Test>
struct Kernels {
    template <bool AnyHit, bool Count>
    [[gnu::always_inline]] static bool run(const Bvh& b, ClosestHitState<Test>& s, TraversalCounters* c) {
        if (!is_valid_ray(s.ray)) return false;  // checked once per ray: kernels need not care
        if (!(s.ray.tmin < 0.0f)) [[likely]] return traverse<AnyHit, Count>(b, s, s.ray.tmin, c);  // nearly every ray
        return traverse_both_halves<AnyHit, Count>(b, s, c);
    }
    /// One pass with s.box_ray over [box_tmin, s.best_t].
    template <bool AnyHit, bool Count>
    [[gnu::always_inline]] static bool traverse(const Bvh& b, ClosestHitState<Test>& s, float box_tmin,
                                                TraversalCounters* c) {
        if constexpr (Kernel == TraversalKernel::iterative)
            return bvh::traverse_iterative<Order, Test, AnyHit, Count>(b, s, box_tmin, c);
        else
            return bvh::traverse_recursive<Order, Test, AnyHit, Count>(b, s, box_tmin, c);
    }
    /// A ray with tmin < 0: the backward half, then the forward half from 0 (ray_box.h,
    /// traverse.h). Out of line, so the common path stays as it was.
    template <bool AnyHit, bool Count>
    [[gnu::noinline]] static bool traverse_both_halves(const Bvh& b, ClosestHitState<Test>& s, TraversalCounters* c) {
        s.box_ray = bvh::RayBoxPrecomp(s.ray, bvh::RayHalf::backward);
        const bool found = traverse<AnyHit, Count>(b, s, s.ray.tmin, c);
        if (!bvh::forward_half_needed<AnyHit>(found, s.best_t)) return found;
        s.box_ray = bvh::RayBoxPrecomp(s.ray, bvh::RayHalf::forward);
        return traverse<AnyHit, Count>(b, s, 0.0f, c) || found;
    }
    static Hit intersect(const Bvh& b, const Ray& ray) {
        ClosestHitState<Test> s(ray);
        run<false, false>(b, s, nullptr);
        return s.hit;
    }
    static bool occluded(const Bvh& b, const Ray& ray) {
        ClosestHitState<Test> s(ray);
        return run<true, false>(b, s, nullptr);
    }
    static Hit counted(const Bvh& b, const Ray& ray, TraversalCounters& c) {
        ClosestHitState<Test> s(ray);
        run<false, true>(b, s, &c);
        return s.hit;
    }
};

struct KernelSet {
    Bvh::IntersectFn intersect;
    Bvh::OccludedFn occluded;
    Bvh::CountedFn counted;
};

template <TraversalKernel K, TraversalOrder O, TriangleTest T>
KernelSet kernel_set() {
    return {&Kernels<K, O, T>::intersect, &Kernels<K, O, T>::occluded, &Kernels<K, O, T>::counted};
}

template <TraversalKernel K, TraversalOrder O>
KernelSet select_test(TriangleTest t) {
    return t == TriangleTest::watertight ? kernel_set<K, O, TriangleTest::watertight>()
                                         : kernel_set<K, O, TriangleTest::moller_trumbore>();
}

template <TraversalKernel K>
KernelSet select_order(TraversalOrder o, TriangleTest t) {
    switch (o) {
        case TraversalOrder::distance: return select_test<K, TraversalOrder::distance>(t);
        case TraversalOrder::split_axis_sign: return select_test<K, TraversalOrder::split_axis_sign>(t);
        case TraversalOrder::centroid_axis: return select_test<K, TraversalOrder::centroid_axis>(t);
    }
    return select_test<K, TraversalOrder::distance>(t);
}

KernelSet select_kernels(const BuildOptions& o) {
    return o.kernel == TraversalKernel::iterative
               ? select_order<TraversalKernel::iterative>(o.order, o.triangle_test)
               : select_order<TraversalKernel::recursive>(o.order, o.triangle_test);
}

bvh::BuildTree run_builder(const bvh::BuildInput& input, const std::string& builder) {
    if (builder == "median-alternate") return bvh::build_median_split(input, bvh::MedianAxis::alternate);
    if (builder == "median-longest") return bvh::build_median_split(input, bvh::MedianAxis::longest);
    if (builder == "sweep-sah") return bvh::build_sweep_sah(input);
    if (builder == "sbvh") return bvh::build_sbvh(input);
    return bvh::build_binned_sah(input);
}

/// Whether `builder` (a name run_builder() takes) needs BuildInput::boxes: binned SAH makes each
/// box from its triangle as it makes its reference, so it gets none (no array of 24 bytes a
/// triangle whose fresh pages the kernel must zero, and one pass less: diorama and bunny builds
/// 0.984-0.995x as long, the same trees; performance.md part 20).
bool builder_takes_boxes(const std::string& builder) { return builder != "binned-sah"; }

}  // namespace

namespace bvh {

namespace {

/// Runs body(i) for i in [0, n) on the current arena's threads (one chunk at a time).
template <typename Body>
void parallel_each(std::size_t n, Body&& body) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1u << 14), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
}

BinaryBuild build_binary_here(std::span<const Triangle> triangles, const BuildOptions& options, bool keep_tree,
                              bool leaf_triangles) {
    // Keep degenerate triangles out. The test is the costly part (double precision), so it runs
    // in parallel. Most meshes have none: then primitive i is triangle i, with no list of the
    // kept triangles (its fresh pages and serial compaction), and a kept tree needs no id pass
    // below.
    const std::size_t degenerate = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, triangles.size(), 1u << 14), std::size_t(0),
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) n += is_degenerate(triangles[i]);
            return n;
        },
        std::plus<>());
    const bool every_triangle = degenerate == 0;
    std::vector<std::uint32_t> kept;  // each kept triangle's primitive id, unless every_triangle
    if (!every_triangle) {  // the test again, for the flags: only for meshes with degenerate triangles
        std::vector<std::uint8_t> flags(triangles.size());
        parallel_each(triangles.size(), [&](std::size_t i) { flags[i] = is_degenerate(triangles[i]); });
        kept.reserve(triangles.size() - degenerate);
        for (std::size_t i = 0; i < triangles.size(); ++i)
            if (!flags[i]) kept.push_back(std::uint32_t(i));
    }
    BuildInput input;  // its triangle_id() maps primitives to primitive ids below too
    input.leaf_size = options.leaf_size;
    input.bins = options.bins;
    input.traversal_cost = options.sah_traversal_cost;
    input.intersection_cost = options.sah_intersection_cost;
    input.triangles = triangles;
    input.triangle_of = kept;
    input.every_triangle = every_triangle;
    input.sbvh_budget = options.sbvh_budget;
    BuildTree tree;
    {
        // The boxes live only while the builder runs (builders copy what they keep).
        UninitVector<BBox> boxes;
        if (builder_takes_boxes(options.builder)) {
            boxes.resize(input.primitive_count());  // written by the parallel loop, so its pages are too
            parallel_each(boxes.size(), [&](std::size_t i) { boxes[i] = input.triangle(i).bounds(); });
            input.boxes = boxes;
        }
        tree = run_builder(input, options.builder);
        input.boxes = {};
    }
    BinaryBuild out;
    FlatTree flat;
    const bool keep = keep_tree && tree.leaves_in_order;  // then prim_order is the leaf order
    if (!keep) {
        flat = flatten(tree);
        tree = {};  // before the reordered triangles are allocated: the peak is lower
        out.nodes = std::move(flat.nodes);
    } else {
        // Builders size their node array for the worst case (2n - 1 nodes, 64 bytes per
        // triangle of heap); the kept tree holds only the slots taken (sbvh's builder does the
        // same). Binned SAH's include a few unused ones, which it zeroes.
        tree.nodes.shrink_to_fit();
    }
    const std::span<const std::uint32_t> leaf_order = keep ? std::span<const std::uint32_t>(tree.prim_order)
                                                           : std::span<const std::uint32_t>(flat.leaf_order);
    const bool ids_in_place = every_triangle && keep;  // the leaf order is made of primitive ids
    if (ids_in_place) out.prim_ids = std::move(tree.prim_order);
    else out.prim_ids.resize(leaf_order.size());
    if (leaf_triangles) out.triangles.resize(out.prim_ids.size());
    if (!ids_in_place || leaf_triangles)
        parallel_each(out.prim_ids.size(), [&](std::size_t i) {
            if (!ids_in_place) out.prim_ids[i] = input.triangle_id(leaf_order[i]);
            if (leaf_triangles) out.triangles[i] = triangles[out.prim_ids[i]];
        });
    if (keep) {
        UninitVector<std::uint32_t>().swap(tree.prim_order);  // prim_ids now holds what the collapse needs
        out.tree = std::move(tree);
    }
    out.degenerate = degenerate;
    if (options.builder == "sbvh") out.references = out.prim_ids.size();
    return out;
}

}  // namespace

void run_on_threads(int threads, const std::function<void()>& fn) {
    if (threads <= 0) return fn();
    tbb::task_arena arena(threads);
    arena.execute(fn);
}

BinaryBuild build_binary(std::span<const Triangle> triangles, const BuildOptions& options, bool keep_tree,
                         bool leaf_triangles) {
    // Every parallel step of the build (oneTBB) runs in an arena of options.threads threads.
    BinaryBuild out;
    run_on_threads(options.threads, [&] { out = build_binary_here(triangles, options, keep_tree, leaf_triangles); });
    return out;
}

}  // namespace bvh

Bvh::Bvh(std::span<const Triangle> triangles, const BuildOptions& options) {
    options.validate();
    const auto start = std::chrono::steady_clock::now();
    bvh::BinaryBuild built = bvh::build_binary(triangles, options);
    nodes_ = std::move(built.nodes);
    triangles_ = std::move(built.triangles);
    prim_ids_ = std::move(built.prim_ids);

    stats_.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    stats_.accel = "bvh";
    stats_.builder = options.builder;
    stats_.triangles = triangles.size();
    stats_.degenerate = built.degenerate;
    stats_.references = built.references;
    stats_.width = 2;
    stats_.isa = "scalar";
    stats_.bytes = nodes_.size() * sizeof(BvhNode) + triangles_.size() * sizeof(Triangle) +
                   prim_ids_.size() * sizeof(std::uint32_t);
    bvh::compute_tree_stats(nodes_, stats_);

    const KernelSet k = select_kernels(options);
    intersect_fn_ = k.intersect;
    occluded_fn_ = k.occluded;
    counted_fn_ = k.counted;
}

}  // namespace boxwood
