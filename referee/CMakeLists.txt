# midsize::referee — MSL rules and game flow over the simulation core, and
# the RefBox 2020 JSON wire format.
find_package(nlohmann_json 3 REQUIRED)
add_library(midsize_referee src/referee.cpp src/refbox.cpp)
add_library(midsize::referee ALIAS midsize_referee)
target_include_directories(midsize_referee
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_referee PUBLIC midsize::sim PRIVATE nlohmann_json::nlohmann_json)

if(NOT MIDSIZE_FUZZ)
  # the operator's tool: one manual referee command through a running server
  add_executable(midsize-referee app/midsize_referee_main.cpp)
  midsize_install_programs(midsize-referee)
  target_link_libraries(midsize-referee PRIVATE midsize::referee midsize::client midsize::proto
    midsize::cli)
endif()

midsize_install_library(midsize_referee)
