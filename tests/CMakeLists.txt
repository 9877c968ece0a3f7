# Every tests/<suite>/test_*.cpp becomes one GoogleTest executable registered with ctest,
# labelled by its suite folder (unit, property, cli, image).
set(BOXWOOD_SCENES_DIR "${PROJECT_SOURCE_DIR}/../shared/scenes" CACHE PATH "Shared test scenes")

add_library(boxwood_test_support STATIC support/test_support.cpp support/synthetic.cpp support/bvh_checks.cpp
  support/accel_cases.cpp)
target_include_directories(boxwood_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
# Under ASan + UBSan (scripts/fuzz --tests) the property suites check fewer rays and repeat fewer
# configurations (test::sanitized_build in support/test_support.h; every kernel, ISA and case still
# runs), so the sanitizer pass fits the CI time; the normal build runs everything.
if(BOXWOOD_SANITIZE)
  target_compile_definitions(boxwood_test_support PUBLIC BOXWOOD_TEST_SANITIZED=1)
endif()
target_link_libraries(boxwood_test_support PUBLIC boxwood_accel boxwood_io boxwood_render GTest::gtest)
target_compile_definitions(boxwood_test_support PUBLIC
  BOXWOOD_SCENES_DIR="${BOXWOOD_SCENES_DIR}"
  BOXWOOD_CLI="$<TARGET_FILE:boxwood>"
  BOXWOOD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

function(boxwood_add_test_suite suite)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/test_*.cpp)
  foreach(source ${sources})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE boxwood_test_support GTest::gtest_main)
    # One precompiled GoogleTest header, made by the first suite and reused by the others (they
    # share its flags): parsing gtest.h took about 1.5 s of each test file's compile, nearly 2 s
    # in the sanitizer build.
    get_property(pch_owner GLOBAL PROPERTY boxwood_test_pch_owner)
    if(pch_owner)
      target_precompile_headers(${name} REUSE_FROM ${pch_owner})
    else()
      target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <string> <vector>)
      set_property(GLOBAL PROPERTY boxwood_test_pch_owner ${name})
    endif()
    add_test(NAME ${suite}.${name} COMMAND ${name})
    set_tests_properties(${suite}.${name} PROPERTIES LABELS ${suite}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    if(suite STREQUAL "cli")
      add_dependencies(${name} boxwood)
    endif()
    if(suite STREQUAL "property")
      # The longest suites: start them first under ctest -j, also in a fresh build tree (no
      # timings recorded yet), so the run does not end on one of them alone.
      set_tests_properties(${suite}.${name} PROPERTIES COST 1000)
    endif()
  endforeach()
endfunction()

boxwood_add_test_suite(unit)
target_link_libraries(test_bench_check PRIVATE boxwood_bench_harness)  # the bench's check itself
boxwood_add_test_suite(property)
boxwood_add_test_suite(cli)
boxwood_add_test_suite(image)

# Float4's scalar fallback (what a build without SSE4.1, e.g. BOXWOOD_NATIVE=OFF, compiles) is
# tested too: the same test file, compiled with SSE4.1 and everything after it turned off.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|i.86")
  add_executable(test_float4_scalar unit/test_float4.cpp)
  target_link_libraries(test_float4_scalar PRIVATE boxwood_warnings GTest::gtest_main)
  target_include_directories(test_float4_scalar PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(test_float4_scalar PRIVATE -mno-sse4.1)
  target_compile_definitions(test_float4_scalar PRIVATE BOXWOOD_TEST_SCALAR_FLOAT4=1)  # asserted there
  add_test(NAME unit.test_float4_scalar COMMAND test_float4_scalar)
  set_tests_properties(unit.test_float4_scalar PROPERTIES LABELS unit)
endif()

# The sbvh's reference clipping is a private header of the BVH builders.
target_include_directories(test_split_reference PRIVATE ${PROJECT_SOURCE_DIR}/src/accel/bvh)
# RayBoxPrecomp (the slab test's per-ray set-up) is a private header of the BVH traversal.
target_include_directories(test_ray_box PRIVATE ${PROJECT_SOURCE_DIR}/src/accel/bvh)
