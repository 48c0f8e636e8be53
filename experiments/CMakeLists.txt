# midsize::experiments — episodes of one action run in-process (chains,
# jobs, samples at 10 Hz), the features of the seed's action models, and
# the chapters' experiments; midsize-learn is its program.
add_library(midsize_experiments src/episodes.cpp src/ch4.cpp src/ch7.cpp src/import.cpp src/rollout.cpp
  src/oracle.cpp src/series.cpp src/shards.cpp src/ch5.cpp src/ch6.cpp)
find_package(nlohmann_json 3 REQUIRED)
add_library(midsize::experiments ALIAS midsize_experiments)
target_include_directories(midsize_experiments
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_experiments
  PUBLIC midsize::sim midsize::models midsize::agents midsize::planning  # an episode's goal carries the robot's motion limits
    midsize::wire nlohmann_json::nlohmann_json  # the oracle reads a recording and reports in JSON
  PRIVATE midsize::replay Threads::Threads)  # the oracle re-simulates with the replay's core

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-learn app/midsize_learn_main.cpp)
  midsize_install_programs(midsize-learn)
  target_link_libraries(midsize-learn PRIVATE midsize::experiments midsize::models midsize::cli
    nlohmann_json::nlohmann_json)
  # a match (or a series) of midsize-server and one bot process per robot, judged by the oracle
  add_executable(midsize-match app/midsize_match_main.cpp)
  midsize_install_programs(midsize-match)
  find_package(Boost 1.74 REQUIRED)
  target_link_libraries(midsize-match PRIVATE midsize::experiments midsize::agents midsize::replay
    Boost::headers midsize::cli Threads::Threads)
  add_dependencies(midsize-match midsize-server midsize-agilo midsize-sparrow)
endif()

midsize_install_library(midsize_experiments)
