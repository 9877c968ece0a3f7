# boxwood_bench_harness: the side-by-side benchmark behind `boxwood bench` (workloads, systems,
# timing, checking against brute force, table and JSON output). Embree 3 is optional.
find_package(embree 3 QUIET)
include(CMakeDependentOption)
cmake_dependent_option(BOXWOOD_WITH_EMBREE "Compare against Embree 3 in `boxwood bench`" ON
                       "embree_FOUND" OFF)

add_library(boxwood_bench_harness STATIC
  workloads.cpp
  boxwood_systems.cpp
  embree_systems.cpp
  checking.cpp
  harness.cpp
  report.cpp
)
target_include_directories(boxwood_bench_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boxwood_bench_harness
  PUBLIC boxwood_accel boxwood_io nlohmann_json::nlohmann_json
  PRIVATE boxwood_warnings TBB::tbb)

if(BOXWOOD_WITH_EMBREE)
  target_link_libraries(boxwood_bench_harness PRIVATE embree)
  target_compile_definitions(boxwood_bench_harness PRIVATE BOXWOOD_HAVE_EMBREE=1)
  message(STATUS "boxwood bench: Embree ${embree_VERSION} found, --vs embree enabled")
else()
  message(STATUS "boxwood bench: built WITHOUT Embree (--vs embree will report that)")
endif()

# Build provenance for the report: commit (refreshed at every build: git_commit.cmake writes
# git_commit.h, replaced only when it changes), compiler flags, build type.
set(git_commit_header ${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.h)
add_custom_target(boxwood_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${git_commit_header}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/git_commit.cmake
  BYPRODUCTS ${git_commit_header}
  COMMENT "boxwood bench: stamping the git commit"
  VERBATIM)
add_dependencies(boxwood_bench_harness boxwood_git_commit)
target_include_directories(boxwood_bench_harness PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
set(flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}} -ffp-contract=off")
if(BOXWOOD_NATIVE)
  string(APPEND flags " -march=native")
endif()
string(STRIP "${flags}" flags)
set_source_files_properties(report.cpp PROPERTIES OBJECT_DEPENDS ${git_commit_header} COMPILE_DEFINITIONS
  "BOXWOOD_CXX_FLAGS=\"${flags}\";BOXWOOD_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
