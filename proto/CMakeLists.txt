# midsize::proto — the wire schemas (generated C++) and the TCP framing.
add_library(midsize_proto
  midsize/v1/midsize.proto
  midsize/v1/log.proto
  midsize/v1/team.proto
  src/frame.cpp)
add_library(midsize::proto ALIAS midsize_proto)
protobuf_generate(TARGET midsize_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_include_directories(midsize_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen>)
target_link_libraries(midsize_proto PUBLIC protobuf::libprotobuf $<BUILD_INTERFACE:midsize::options>)
# generated code is not ours to keep -Wpedantic clean
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/gen/midsize/v1/midsize.pb.cc
  ${CMAKE_CURRENT_BINARY_DIR}/gen/midsize/v1/log.pb.cc
  ${CMAKE_CURRENT_BINARY_DIR}/gen/midsize/v1/team.pb.cc
  PROPERTIES COMPILE_OPTIONS "-Wno-pedantic;-Wno-unused-parameter")

midsize_install_library(midsize_proto)
