# libFuzzer harnesses, one per input path (BOXWOOD_FUZZ=ON, clang only; scripts/fuzz builds and
# runs them). Every boxwood library is compiled with -fsanitize=fuzzer-no-link for coverage and
# with ASan + UBSan (BOXWOOD_SANITIZE); each harness links the libFuzzer driver.
foreach(harness obj ply gltf glb rays cameras cli)
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_link_libraries(fuzz_${harness} PRIVATE boxwood_accel boxwood_io boxwood_warnings)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_cli PRIVATE boxwood_cli_objects)
