# midsize::replay — reading recordings: summary, re-simulation, evaluation,
# the player, pictures and videos; midsize-replay.
find_package(Boost 1.74 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(nlohmann_json 3 REQUIRED)
add_library(midsize_replay src/analysis.cpp src/eval.cpp src/groundtruth.cpp src/player.cpp
  src/render.cpp)
add_library(midsize::replay ALIAS midsize_replay)
target_include_directories(midsize_replay PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> ${OpenCV_INCLUDE_DIRS})
target_link_libraries(midsize_replay PUBLIC midsize::wire midsize::match midsize::net midsize::web midsize::sim
  midsize::referee midsize::groundtruth
  nlohmann_json::nlohmann_json ${OpenCV_LIBS} PRIVATE Boost::headers)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-replay app/midsize_replay_main.cpp)
  midsize_install_programs(midsize-replay)
  target_link_libraries(midsize-replay PRIVATE midsize::replay midsize::cli
    midsize::experiments)  # oracle: the bots' roll-outs, above the replay
endif()

midsize_install_library(midsize_replay)
