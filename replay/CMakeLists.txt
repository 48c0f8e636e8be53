# midsize::replay_log — the match log format (what the server records with);
# midsize::replay — reading recordings: summary, re-simulation; midsize-replay.
find_package(Boost 1.74 REQUIRED)
add_library(midsize_replay_log src/log.cpp)
add_library(midsize::replay_log ALIAS midsize_replay_log)
target_include_directories(midsize_replay_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(midsize_replay_log PUBLIC midsize::proto PRIVATE Boost::headers)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(nlohmann_json 3 REQUIRED)
add_library(midsize_replay src/analysis.cpp src/eval.cpp src/groundtruth.cpp src/player.cpp
  src/render.cpp)
add_library(midsize::replay ALIAS midsize_replay)
target_include_directories(midsize_replay PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(midsize_replay PUBLIC midsize::replay_log midsize::sim midsize::referee
  midsize::groundtruth
  nlohmann_json::nlohmann_json ${OpenCV_LIBS} PRIVATE midsize::server Boost::headers)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-replay app/midsize_replay_main.cpp)
  target_link_libraries(midsize-replay PRIVATE midsize::replay CLI11::CLI11)
endif()
