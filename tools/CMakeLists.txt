# The `boxwood` command-line tool: one file per subcommand (cmd_<name>.cpp registers itself),
# thin over the library. The commands are an OBJECT library so that every self-registering
# cmd_*.cpp is linked (a static library would drop them) into the CLI and into fuzz/fuzz_cli.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_library(boxwood_cli_objects OBJECT app.cpp cli_common.cpp ${command_sources})
target_include_directories(boxwood_cli_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boxwood_cli_objects PUBLIC
  boxwood_accel boxwood_io boxwood_render boxwood_bench_harness boxwood_warnings
  CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(boxwood main.cpp)
target_link_libraries(boxwood PRIVATE boxwood_cli_objects boxwood_warnings)
