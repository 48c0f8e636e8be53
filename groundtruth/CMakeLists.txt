# midsize::groundtruth — overhead cameras rendered from the world state and a
# colour-marker detection pipeline (OpenCV), SSL-Vision output, midsize-groundtruth.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json 3 REQUIRED)
add_library(midsize_groundtruth src/camera.cpp src/render.cpp src/system.cpp src/evaluation.cpp)
add_library(midsize::groundtruth ALIAS midsize_groundtruth)
target_include_directories(midsize_groundtruth
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${OpenCV_INCLUDE_DIRS}
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_groundtruth
  PUBLIC midsize::sim Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS})

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-groundtruth app/midsize_groundtruth_main.cpp)
  target_link_libraries(midsize-groundtruth PRIVATE midsize::groundtruth CLI11::CLI11)
endif()
