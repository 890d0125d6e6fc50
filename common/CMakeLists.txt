# Libraries with no main(). model/ and control/ hold the math: no DDS, no
# files, no clocks.

add_library(holdfast_util STATIC util/json.cpp)
target_include_directories(holdfast_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_util PRIVATE holdfast_warnings)

add_library(holdfast_model STATIC
  model/allocation.cpp
  model/bounds.cpp
  model/dynamics.cpp
  model/plant.cpp)
target_include_directories(holdfast_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_model PUBLIC Eigen3::Eigen PRIVATE holdfast_warnings)

add_library(holdfast_config STATIC
  config/check.cpp
  config/loader.cpp
  config/setup.cpp
  config/validate.cpp)
target_include_directories(holdfast_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(holdfast_config
  PUBLIC holdfast_config_proto holdfast_model
  PRIVATE holdfast_util holdfast_warnings)
target_compile_definitions(holdfast_config PRIVATE
  HOLDFAST_DEFAULT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/config")
