# midsize::sim — the simulation core: match model and loader, Box2D world,
# perception, team radio. Runs in-process with no network.
add_library(midsize_sim
  src/match_loader.cpp
  src/model_codec.cpp
  src/detail/model_checks.cpp
  src/simulation.cpp
  src/physics_replay.cpp
  src/scripts.cpp
  src/detail/physics_world.cpp
  src/detail/perception.cpp
  src/detail/radio_channel.cpp)
add_library(midsize::sim ALIAS midsize_sim)
target_include_directories(midsize_sim
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(midsize_sim PRIVATE MIDSIZE_CONFIG_DIR="${MIDSIZE_CONFIG_DIR}")
target_link_libraries(midsize_sim
  PUBLIC midsize::options
  PRIVATE box2d::box2d yaml-cpp)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-sim app/midsize_sim_main.cpp)
  target_link_libraries(midsize-sim PRIVATE midsize::sim midsize::referee CLI11::CLI11)
endif()
