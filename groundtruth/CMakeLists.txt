# midsize::groundtruth — overhead cameras rendered from the world state and a
# colour-marker detection pipeline (OpenCV), SSL-Vision output, midsize-groundtruth.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
add_library(midsize_groundtruth proto/ssl_vision.proto src/camera.cpp src/render.cpp src/system.cpp
  src/evaluation.cpp src/ssl_vision.cpp src/calibration.cpp)
add_library(midsize::groundtruth ALIAS midsize_groundtruth)
protobuf_generate(TARGET midsize_groundtruth LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/proto
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/gen/proto/ssl_vision.pb.cc
  PROPERTIES COMPILE_OPTIONS "-Wno-pedantic;-Wno-unused-parameter")
target_include_directories(midsize_groundtruth
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> ${OpenCV_INCLUDE_DIRS}
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen/proto> $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_groundtruth
  PUBLIC midsize::sim Eigen3::Eigen nlohmann_json::nlohmann_json protobuf::libprotobuf ${OpenCV_LIBS}
  PRIVATE midsize::sim_testing Boost::headers)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-groundtruth app/midsize_groundtruth_main.cpp)
  midsize_install_programs(midsize-groundtruth)
  target_link_libraries(midsize-groundtruth PRIVATE midsize::groundtruth midsize::sim_testing
    midsize::cli)
endif()

midsize_install_library(midsize_groundtruth)
