find_package(CLI11 REQUIRED)

# `holdfast-cli`: the subcommands behind tools/holdfast that run in one process.
add_executable(holdfast_cli
  cli/compare_command.cpp
  cli/config_command.cpp
  cli/main.cpp
  cli/run_common.cpp
  cli/sim_command.cpp)
set_target_properties(holdfast_cli PROPERTIES OUTPUT_NAME holdfast-cli)
target_link_libraries(holdfast_cli PRIVATE holdfast_sim holdfast_config holdfast_util CLI11::CLI11 holdfast_warnings)
target_compile_definitions(holdfast_cli PRIVATE HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
