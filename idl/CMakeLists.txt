# Generated code goes to the build tree (never committed): ${HOLDFAST_GEN_DIR}/idl/*.
set(HOLDFAST_GEN_DIR ${CMAKE_BINARY_DIR}/gen CACHE INTERNAL "generated sources")
file(MAKE_DIRECTORY ${HOLDFAST_GEN_DIR}/idl)

# protoc with the source root as import path, so files are named idl/<x>.proto
# and included as "idl/<x>.pb.h".
function(holdfast_protoc out_var)
  set(outputs)
  foreach(proto ${ARGN})
    get_filename_component(name ${proto} NAME_WE)
    set(pb_h ${HOLDFAST_GEN_DIR}/idl/${name}.pb.h)
    set(pb_cc ${HOLDFAST_GEN_DIR}/idl/${name}.pb.cc)
    add_custom_command(
      OUTPUT ${pb_h} ${pb_cc}
      COMMAND protobuf::protoc --cpp_out=${HOLDFAST_GEN_DIR}
              -I ${CMAKE_SOURCE_DIR} -I ${Protobuf_INCLUDE_DIRS} ${proto}
      DEPENDS ${proto} protobuf::protoc
      COMMENT "protoc ${name}.proto"
      VERBATIM)
    list(APPEND outputs ${pb_cc})
  endforeach()
  set(${out_var} ${outputs} PARENT_SCOPE)
endfunction()

# Configuration schema (Protobuf text format files under deploy/config/).
holdfast_protoc(config_sources ${CMAKE_CURRENT_SOURCE_DIR}/config.proto)
add_library(holdfast_config_proto STATIC ${config_sources})
target_include_directories(holdfast_config_proto SYSTEM PUBLIC ${HOLDFAST_GEN_DIR})
target_link_libraries(holdfast_config_proto PUBLIC protobuf::libprotobuf)
