# The `boxwood` command-line tool: one file per subcommand, thin over the library.
add_executable(boxwood
  main.cpp
  cli_common.cpp
  cmd_raycast.cpp
  cmd_stats.cpp
)
target_link_libraries(boxwood PRIVATE
  boxwood_accel boxwood_io boxwood_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
