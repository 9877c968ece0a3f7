# boxwood_accel: the Accel interface, brute force, the BVH (builders + traversal), grid, octree.
add_library(boxwood_accel STATIC
  accel.cpp
  brute_force.cpp
  bvh/bvh.cpp
  bvh/flatten.cpp
  bvh/builders/median_split.cpp
  bvh/builders/sweep_sah.cpp
  bvh/builders/binned_sah.cpp
  grid/grid.cpp
  octree/octree.cpp
)
target_include_directories(boxwood_accel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bvh)
target_link_libraries(boxwood_accel PUBLIC boxwood_geometry TBB::tbb)
