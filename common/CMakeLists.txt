# Libraries with no main(). model/ and control/ hold the math: no DDS, no
# files, no clocks.

add_library(holdfast_util STATIC util/install_layout.cpp util/json.cpp util/output_file.cpp)
target_include_directories(holdfast_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_util PRIVATE holdfast_warnings)
# The checkout the binaries come from; an installed tree is found at run time
# (util/install_layout.h).
set_source_files_properties(util/install_layout.cpp PROPERTIES
  COMPILE_DEFINITIONS HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_library(holdfast_model STATIC
  model/allocation.cpp
  model/bounds.cpp
  model/disturbance.cpp
  model/dynamics.cpp
  model/jacobian.cpp
  model/plant.cpp
  model/thruster.cpp)
target_include_directories(holdfast_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_model PUBLIC Eigen3::Eigen PRIVATE holdfast_warnings)

# The navigation math (issue #11): simulated sensors and the filter. No DDS, files or clocks.
add_library(holdfast_nav STATIC
  nav/eskf.cpp
  nav/sensors.cpp)
target_include_directories(holdfast_nav PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_nav PUBLIC holdfast_model PRIVATE holdfast_warnings)

find_package(Ceres REQUIRED)
find_package(Threads REQUIRED)

add_library(holdfast_control STATIC
  control/allocator.cpp
  control/controller.cpp
  control/mpc.cpp
  control/mpc_riccati.cpp
  control/problem_module.cpp
  control/small_qp.cpp
  control/observer.cpp
  control/secondary_law.cpp
  control/types.cpp
  ops/setpoint.cpp
  ops/reference_model.cpp
  ops/vehicle_mode.cpp
  ops/vehicle_ops.cpp)
target_include_directories(holdfast_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_control
  PUBLIC holdfast_model Threads::Threads ${CMAKE_DL_LIBS}
  PRIVATE Ceres::ceres holdfast_util holdfast_warnings)

# The ceres::Problem back end (control/problem_backend.h), the only caller of
# ceres::Solve and so of Ceres's sparse linear solvers' 15 shared libraries:
# a module beside the executables, loaded by the Mpcs that use it. Only its
# entry point is exported (Ceres's archive stays inside it). Whatever links
# holdfast_control builds it first.
add_library(holdfast_ceres_problem MODULE control/mpc_problem.cpp)
set_target_properties(holdfast_ceres_problem PROPERTIES
  PREFIX "" OUTPUT_NAME holdfast-ceres-problem
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(holdfast_ceres_problem PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_ceres_problem PRIVATE Ceres::ceres holdfast_model holdfast_warnings)
target_link_options(holdfast_ceres_problem PRIVATE LINKER:--exclude-libs,ALL)
add_dependencies(holdfast_control holdfast_ceres_problem)

add_library(holdfast_config STATIC
  config/check.cpp
  config/loader.cpp
  config/overrides.cpp
  config/setup.cpp
  config/validate.cpp)

target_include_directories(holdfast_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_config
  PUBLIC holdfast_config_proto holdfast_model holdfast_control holdfast_nav
  PRIVATE holdfast_util holdfast_warnings)

# The closed loop in one process (sim, compare, bench) and its figures.
add_library(holdfast_sim STATIC
  sim/closed_loop.cpp
  sim/inject.cpp
  sim/metrics.cpp
  sim/operator.cpp
  sim/report.cpp)
target_include_directories(holdfast_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_sim
  PUBLIC holdfast_nav holdfast_config holdfast_control holdfast_model
  PRIVATE holdfast_util holdfast_warnings)

# The only code that includes Fast DDS headers.
add_library(holdfast_transport STATIC
  transport/domain.cpp
  transport/fastdds_log.cpp
  transport/security.cpp
  transport/transport.cpp)
target_include_directories(holdfast_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_transport PUBLIC holdfast_msgs PRIVATE holdfast_warnings)

# LCM-style telemetry: logs written through liblcm's event-log API, read back
# with a bounds-checked reader of our own, decoded with the log's own schema.
find_library(LCM_LIBRARY lcm REQUIRED)
find_path(LCM_INCLUDE_DIR lcm/eventlog.h REQUIRED)
add_library(holdfast_telemetry STATIC
  telemetry/log_reader.cpp
  telemetry/log_writer.cpp
  telemetry/schema.cpp)
target_include_directories(holdfast_telemetry PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(holdfast_telemetry SYSTEM PRIVATE ${LCM_INCLUDE_DIR})
target_link_libraries(holdfast_telemetry
  PUBLIC holdfast_telemetry_msgs
  PRIVATE ${LCM_LIBRARY} holdfast_warnings)
