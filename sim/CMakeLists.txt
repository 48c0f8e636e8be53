# midsize::sim — the simulation core: match model and loader, Box2D world,
# perception, team radio. Runs in-process with no network.
add_library(midsize_sim
  src/match_loader.cpp
  src/model_codec.cpp
  src/detail/model_checks.cpp
  src/simulation.cpp
  src/detail/physics_world.cpp
  src/detail/perception.cpp
  src/detail/radio_channel.cpp)
add_library(midsize::sim ALIAS midsize_sim)
target_include_directories(midsize_sim
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(midsize_sim PRIVATE MIDSIZE_CONFIG_DIR="${MIDSIZE_CONFIG_DIR}")
target_link_libraries(midsize_sim
  PUBLIC $<BUILD_INTERFACE:midsize::options>
  PRIVATE box2d::box2d yaml-cpp)

# midsize::sim_testing — fixtures on the core for tests, benchmarks and the
# cameras' dynamic evaluation: scripted players, the bare-physics replay.
add_library(midsize_sim_testing testing/src/scripts.cpp testing/src/physics_replay.cpp)
add_library(midsize::sim_testing ALIAS midsize_sim_testing)
target_include_directories(midsize_sim_testing
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/testing/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_sim_testing PUBLIC midsize::sim PRIVATE box2d::box2d)

midsize_install_library(midsize_sim midsize_sim_testing)
