# midsize::agents — the bots: belief state, radio, implicit coordination,
# team play, the AGILO and Sparrow brains, and matches of bots in-process.
add_library(midsize_agents
  src/time_model.cpp src/kalman.cpp src/belief.cpp src/radio.cpp src/team.cpp src/bot.cpp
  src/agilo.cpp src/sparrow.cpp src/match.cpp src/action_models.cpp src/failure_prediction.cpp src/refinement.cpp src/assertion.cpp)
add_library(midsize::agents ALIAS midsize_agents)
target_include_directories(midsize_agents PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_agents PUBLIC midsize::proto midsize::client midsize::sim midsize::models midsize::planning Eigen3::Eigen
  PRIVATE midsize::server)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-agilo app/midsize_agilo_main.cpp)
  midsize_install_programs(midsize-agilo)
  target_link_libraries(midsize-agilo PRIVATE midsize::agents midsize::cli)
  add_executable(midsize-sparrow app/midsize_sparrow_main.cpp)
  midsize_install_programs(midsize-sparrow)
  target_link_libraries(midsize-sparrow PRIVATE midsize::agents midsize::cli)
endif()

midsize_install_library(midsize_agents)
