// The wide BVH's reference kernels: the scalar node test (intersect_box on each child).
#define BOXWOOD_WIDE_TARGET
#include "wide/wide_traverse.h"

namespace boxwood::bvh {

WideBvh::KernelSet wide_kernels_scalar(int width, TriangleTest test) {
    return select_wide_kernels<ScalarNodeTest>(width, test);
}

}  // namespace boxwood::bvh
