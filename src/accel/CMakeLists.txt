# boxwood_accel: the Accel interface, brute force, the BVH (builders + traversal), the kD-tree, the BIH, the grid and the octree.
add_library(boxwood_accel STATIC
  accel.cpp
  brute_force.cpp
  bvh/bvh.cpp
  bvh/flatten.cpp
  bvh/builders/median_split.cpp
  bvh/builders/sweep_sah.cpp
  bvh/builders/binned_sah.cpp
  bvh/builders/sbvh.cpp
  kdtree/kdtree_build.cpp
  kdtree/kdtree.cpp
  bih/bih.cpp
  grid/grid.cpp
  octree/octree.cpp
  bvh/wide_bvh.cpp
  bvh/wide/kernels_scalar.cpp
  bvh/wide/kernels_avx2.cpp    # AVX2 through target attributes: builds in portable binaries
  bvh/wide/kernels_avx512.cpp  # AVX-512 F + VL, likewise; chosen at run time (simd_isa_supported)
  bvh/wide/packet_scalar.cpp   # packet traversal (8/16 rays): the reference twin
  bvh/wide/packet_avx2.cpp
  bvh/wide/packet_avx512.cpp
)
target_include_directories(boxwood_accel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bvh)
if(BOXWOOD_SANITIZE)
  # UBSan's pointer-overflow check is left out of the wide kernels only: with it clang spent 105 s
  # more on these six files (packet_scalar.cpp 103 s instead of 21 s: the checks on every lane
  # loop of ScalarLanes), a fifth of the sanitizer build. ASan still checks every access they make.
  set_source_files_properties(bvh/wide/kernels_scalar.cpp bvh/wide/kernels_avx2.cpp bvh/wide/kernels_avx512.cpp
    bvh/wide/packet_scalar.cpp bvh/wide/packet_avx2.cpp bvh/wide/packet_avx512.cpp
    PROPERTIES COMPILE_OPTIONS -fno-sanitize=pointer-overflow)
endif()
# gcc's register allocator weighing register pressure in loops (-fira-loop-pressure) on the
# AVX2 single-ray walk: 2.0% fewer instructions for Moller-Trumbore diffuse rays on the bunny
# (refills from the stack 3.61M -> 2.91M in 50k calls), 1.9% for primary, 0.2% watertight;
# timing within noise or better (docs/performance.md, part 11). clang has no such flag.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_property(SOURCE bvh/wide/kernels_avx2.cpp APPEND PROPERTY COMPILE_OPTIONS -fira-loop-pressure)
endif()
target_link_libraries(boxwood_accel PUBLIC boxwood_geometry TBB::tbb)
