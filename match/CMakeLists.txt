# midsize::match — the one match core below every way of running a match:
# simulation, referee and cameras stepped together, inputs through one door.
add_library(midsize_match src/match_core.cpp src/cameras.cpp)
add_library(midsize::match ALIAS midsize_match)
target_include_directories(midsize_match PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_match
  PUBLIC midsize::sim midsize::referee midsize::groundtruth midsize::wire midsize::proto)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-sim app/midsize_sim_main.cpp)
  midsize_install_programs(midsize-sim)
  target_link_libraries(midsize-sim PRIVATE midsize::match midsize::sim_testing midsize::cli)
endif()

midsize_install_library(midsize_match)
