# midsize::referee — MSL rules and game flow over the simulation core, and
# the RefBox 2020 JSON codec.
add_library(midsize_referee src/referee.cpp)
add_library(midsize::referee ALIAS midsize_referee)
target_include_directories(midsize_referee
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_referee PUBLIC midsize::sim)
