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

# Build provenance for the report: commit (at configure time), compiler flags, build type.
find_package(Git QUIET)
set(BOXWOOD_GIT_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE commit_status)
  if(commit_status EQUAL 0 AND commit)
    set(BOXWOOD_GIT_COMMIT "${commit}")
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE dirty ERROR_QUIET)
    if(dirty)
      set(BOXWOOD_GIT_COMMIT "${commit}-dirty")
    endif()
  endif()
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
set(flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}} -ffp-contract=off")
if(BOXWOOD_NATIVE)
  string(APPEND flags " -march=native")
endif()
string(STRIP "${flags}" flags)
set_source_files_properties(report.cpp PROPERTIES COMPILE_DEFINITIONS
  "BOXWOOD_GIT_COMMIT=\"${BOXWOOD_GIT_COMMIT}\";BOXWOOD_CXX_FLAGS=\"${flags}\";BOXWOOD_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
