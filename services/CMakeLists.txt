find_package(CLI11 REQUIRED)

# `holdfast-cli`: the subcommands behind tools/holdfast that run in one process.
add_executable(holdfast_cli
  cli/compare_command.cpp
  cli/config_command.cpp
  cli/log_command.cpp
  cli/main.cpp
  cli/operator_command.cpp
  cli/recorder.cpp
  cli/replay_command.cpp
  cli/run_common.cpp
  cli/sil_command.cpp
  cli/shm_command.cpp
  cli/sim_command.cpp
  cli/supervisor.cpp)
set_target_properties(holdfast_cli PROPERTIES OUTPUT_NAME holdfast-cli)
target_link_libraries(holdfast_cli PRIVATE holdfast_logdata holdfast_sim holdfast_service holdfast_telemetry holdfast_config holdfast_util CLI11::CLI11 holdfast_warnings)
target_compile_definitions(holdfast_cli PRIVATE HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Shared by the service mains: flags, config, participant, signals, READY/STATS.
find_package(spdlog REQUIRED)
add_library(holdfast_service STATIC
  common/messages.cpp
  common/nav_messages.cpp
  common/service.cpp
  common/step_assembler.cpp)
target_link_libraries(holdfast_service
  PUBLIC holdfast_transport holdfast_config holdfast_control holdfast_sim CLI11::CLI11 spdlog::spdlog
  PRIVATE holdfast_util holdfast_warnings)
target_compile_definitions(holdfast_service PRIVATE HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A log read into memory (holdfast log, replay; the telemetry tests and fuzzer).
add_library(holdfast_logdata STATIC cli/log_data.cpp)
target_link_libraries(holdfast_logdata PUBLIC holdfast_service holdfast_telemetry holdfast_config PRIVATE holdfast_warnings)

# The five processes of the design, named exactly holdfast-<service>.
foreach(svc plant disturbance controller allocator logger navigator)
  add_executable(holdfast_${svc} ${svc}/main.cpp ${svc}/${svc}_node.cpp)
  set_target_properties(holdfast_${svc} PROPERTIES OUTPUT_NAME holdfast-${svc})
  target_link_libraries(holdfast_${svc} PRIVATE holdfast_service holdfast_sim holdfast_util holdfast_warnings)
endforeach()
target_link_libraries(holdfast_logger PRIVATE holdfast_telemetry)
# The version recorded in every log.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} describe --always --dirty
                OUTPUT_VARIABLE HOLDFAST_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HOLDFAST_GIT)
  set(HOLDFAST_GIT "unknown")
endif()
target_compile_definitions(holdfast_logger PRIVATE HOLDFAST_VERSION="${PROJECT_VERSION}+${HOLDFAST_GIT}")
