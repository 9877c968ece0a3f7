// The packet kernels' reference twin: ScalarLanes (plain loops over the lanes), the same
// traversal as the AVX2 and AVX-512 packet kernels, for any CPU.
#define BOXWOOD_WIDE_TARGET
#include "wide/packet_traverse.h"
#include "wide/wide_kernels.h"

namespace boxwood::bvh {

WideBvh::PacketKernelSet packet_kernels_scalar(int width, TriangleTest test) {
    return select_packet_kernels<ScalarLanes>(width, test);
}

}  // namespace boxwood::bvh
