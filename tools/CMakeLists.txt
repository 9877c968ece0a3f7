# The `boxwood` command-line tool: one file per subcommand (cmd_<name>.cpp registers itself),
# thin over the library.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(boxwood main.cpp cli_common.cpp ${command_sources})
target_link_libraries(boxwood PRIVATE
  boxwood_accel boxwood_io boxwood_render boxwood_bench_harness boxwood_warnings
  CLI11::CLI11 nlohmann_json::nlohmann_json)
