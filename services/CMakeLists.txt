find_package(CLI11 REQUIRED)

# `holdfast-cli`: the subcommands behind tools/holdfast that run in one
# process. The library is its command line and commands (the fuzzer parses
# the same tree); the executable is main().
add_library(holdfast_cli_lib STATIC
  cli/app.cpp
  cli/command_line.cpp
  cli/compare_command.cpp
  cli/config_command.cpp
  cli/dds_cli.cpp
  cli/log_command.cpp
  cli/operator_command.cpp
  cli/recorder.cpp
  cli/replay_command.cpp
  cli/replay_publish.cpp
  cli/run_common.cpp
  cli/sil_command.cpp
  cli/shm_command.cpp
  cli/sim_command.cpp
  cli/supervisor.cpp)
target_link_libraries(holdfast_cli_lib
  PUBLIC holdfast_station_lib holdfast_logdata holdfast_sim holdfast_service holdfast_telemetry holdfast_config holdfast_util CLI11::CLI11
  PRIVATE holdfast_warnings)
# Two executables (cli/dds_cli.h): holdfast-cli runs the subcommands that
# need no DDS participant and hands the rest to holdfast-cli-dds. From the
# same archives it pulls in only what those subcommands use, and with
# --as-needed (top CMakeLists.txt) records no library they do not call: no
# Fast DDS, no OpenSSL
# (Cli.TheOfflineCommandsLoadNoFastDdsAndTheRestRunInHoldfastCliDds in
# tests/sim/sim_cli_test.cpp checks its NEEDED entries).
add_executable(holdfast_cli cli/main.cpp)
set_target_properties(holdfast_cli PROPERTIES OUTPUT_NAME holdfast-cli)
target_link_libraries(holdfast_cli PRIVATE holdfast_cli_lib holdfast_warnings)
add_executable(holdfast_cli_dds cli/dds_main.cpp)
set_target_properties(holdfast_cli_dds PROPERTIES OUTPUT_NAME holdfast-cli-dds)
target_link_libraries(holdfast_cli_dds PRIVATE holdfast_cli_lib holdfast_warnings)

# Shared by the service mains: flags, config, participant, signals, READY/STATS.
find_package(spdlog REQUIRED)
add_library(holdfast_service STATIC
  common/link_messages.cpp
  common/messages.cpp
  common/operator_link.cpp
  common/vehicle_view.cpp
  common/nav_messages.cpp
  common/service.cpp
  common/stage_times.cpp
  common/step_assembler.cpp
  common/strict_numbers.cpp)
target_link_libraries(holdfast_service
  PUBLIC holdfast_transport holdfast_config holdfast_control holdfast_sim CLI11::CLI11 spdlog::spdlog
  PRIVATE holdfast_util holdfast_warnings)

# A log read into memory (holdfast log, replay; the telemetry tests and fuzzer).
add_library(holdfast_logdata STATIC cli/log_data.cpp cli/controller_log.cpp)
target_link_libraries(holdfast_logdata PUBLIC holdfast_service holdfast_telemetry holdfast_config PRIVATE holdfast_warnings)

# The five processes of the design, named exactly holdfast-<service>.
foreach(svc plant disturbance controller allocator logger navigator)
  add_executable(holdfast_${svc} ${svc}/main.cpp ${svc}/${svc}_node.cpp)
  set_target_properties(holdfast_${svc} PROPERTIES OUTPUT_NAME holdfast-${svc})
  target_link_libraries(holdfast_${svc} PRIVATE holdfast_service holdfast_sim holdfast_util holdfast_warnings)
endforeach()
# A topic drained as Protobuf into a sink: the logger's and the station's.
add_library(holdfast_channels STATIC common/log_channel.cpp)
target_link_libraries(holdfast_channels PUBLIC holdfast_service holdfast_telemetry PRIVATE holdfast_warnings)
target_link_libraries(holdfast_logger PRIVATE holdfast_channels holdfast_telemetry)
# The version recorded in every log, taken at every build (version.cmake).
set(HOLDFAST_VERSION_HEADER ${CMAKE_BINARY_DIR}/gen/version/holdfast_version.h)
add_custom_target(holdfast_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -DOUT=${HOLDFAST_VERSION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/common/version.cmake
  BYPRODUCTS ${HOLDFAST_VERSION_HEADER}
  VERBATIM)
add_dependencies(holdfast_channels holdfast_version_header)
target_include_directories(holdfast_channels PRIVATE ${CMAKE_BINARY_DIR}/gen/version)

# holdfast-station (issue #13): web console and Foxglove bridge, Boost.Beast
# (header-only, Debian's libboost-dev). Beast is heavy to compile: it is in
# web_server.cpp only.
find_package(Boost 1.74 REQUIRED)
set(HOLDFAST_STATION_GEN ${HOLDFAST_GEN_DIR}/services/station)
add_custom_command(
  OUTPUT ${HOLDFAST_STATION_GEN}/station_api.pb.h ${HOLDFAST_STATION_GEN}/station_api.pb.cc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HOLDFAST_STATION_GEN}
  COMMAND protobuf::protoc --cpp_out=${HOLDFAST_GEN_DIR} -I ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/station/station_api.proto
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/station/station_api.proto protobuf::protoc
  COMMENT "protoc station_api.proto"
  VERBATIM)
add_library(holdfast_station_lib STATIC
  station/station_client.cpp
  station/station_file.cpp
  station/station_node.cpp
  station/web_server.cpp
  ${HOLDFAST_STATION_GEN}/station_api.pb.cc)
target_include_directories(holdfast_station_lib SYSTEM PUBLIC ${HOLDFAST_GEN_DIR})
target_link_libraries(holdfast_station_lib PUBLIC holdfast_channels holdfast_service holdfast_telemetry Boost::headers protobuf::libprotobuf
  PRIVATE holdfast_util holdfast_warnings)
add_executable(holdfast_station station/main.cpp)
set_target_properties(holdfast_station PROPERTIES OUTPUT_NAME holdfast-station)
target_link_libraries(holdfast_station PRIVATE holdfast_station_lib holdfast_warnings)

# holdfast-link (issue #13): the vehicle's one participant on the link.
add_executable(holdfast_link link/main.cpp link/link_node.cpp)
set_target_properties(holdfast_link PROPERTIES OUTPUT_NAME holdfast-link)
target_link_libraries(holdfast_link PRIVATE holdfast_service holdfast_util holdfast_warnings)
