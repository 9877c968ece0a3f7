# bvh_report: the foundation's measurement of every BVH builder x order policy on a scene
# (build ms, SAH cost, Mrays/s on primary and diffuse rays, one thread, medians).
add_executable(bvh_report bvh_report.cpp)
target_link_libraries(bvh_report PRIVATE boxwood_bench_harness boxwood_accel boxwood_io boxwood_warnings)

# render_overhead: the renderer's overhead against raw intersect_batch throughput on the same
# primary rays (pixel centres, depth integrator), median of 5, 1 thread and all threads.
add_executable(render_overhead render_overhead.cpp)
target_link_libraries(render_overhead PRIVATE boxwood_render boxwood_io boxwood_warnings)
target_compile_definitions(render_overhead PRIVATE BOXWOOD_SCENES_DIR="${PROJECT_SOURCE_DIR}/../shared/scenes")

# micro_kernels: Google Benchmark kernels (slab test, triangle tests, one traversal step, a
# leaf). They include the BVH's private traversal headers, read-only.
if(benchmark_FOUND)
  add_executable(micro_kernels micro_kernels.cpp)
  target_include_directories(micro_kernels PRIVATE ${PROJECT_SOURCE_DIR}/src/accel/bvh)
  target_link_libraries(micro_kernels PRIVATE boxwood_accel boxwood_warnings benchmark::benchmark)
else()
  message(STATUS "Google Benchmark not found: micro_kernels is not built (install libbenchmark-dev)")
endif()

# build_memory: build ms, Mtris/s and peak heap bytes per triangle of one build (counting
# operator new), e.g. on a synthetic 10M-triangle scene. A bench, not a test: seconds and GBs.
add_executable(build_memory build_memory.cpp)
target_link_libraries(build_memory PRIVATE boxwood_bench_harness boxwood_accel boxwood_io boxwood_warnings)
