# midsize::wire — between the core's types and the wire: conversions to and
# from proto/midsize/v1, the match log format, the recorder.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(midsize_wire src/convert.cpp src/log.cpp src/recorder.cpp src/monitor_json.cpp)
add_library(midsize::wire ALIAS midsize_wire)
target_include_directories(midsize_wire PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_wire
  PUBLIC midsize::sim midsize::proto midsize::referee midsize::groundtruth
  PRIVATE Boost::headers nlohmann_json::nlohmann_json)
target_compile_definitions(midsize_wire PRIVATE MIDSIZE_VERSION="${PROJECT_VERSION}")

midsize_install_library(midsize_wire)
