#pragma once
/// \file wide_kernels.h
/// The wide-BVH kernel sets, one function per ISA translation unit. The AVX2 and AVX-512 ones
/// may only be called when simd_isa_supported() says the CPU has the ISA.
#include "boxwood/accel/bvh/wide_bvh.h"

namespace boxwood::bvh {

WideBvh::KernelSet wide_kernels_scalar(int width, TriangleTest test);  ///< kernels_scalar.cpp
WideBvh::KernelSet wide_kernels_avx2(int width, TriangleTest test);    ///< kernels_avx2.cpp
WideBvh::KernelSet wide_kernels_avx512(int width, TriangleTest test);  ///< kernels_avx512.cpp

/// Packet kernels, one function per ISA translation unit.
WideBvh::PacketKernelSet packet_kernels_scalar(int width, TriangleTest test);  ///< packet_scalar.cpp
WideBvh::PacketKernelSet packet_kernels_avx2(int width, TriangleTest test);    ///< packet_avx2.cpp
WideBvh::PacketKernelSet packet_kernels_avx512(int width, TriangleTest test);  ///< packet_avx512.cpp

}  // namespace boxwood::bvh
