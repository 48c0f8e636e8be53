# midsize::server — the networked match server.
find_package(Boost 1.74 REQUIRED)
add_library(midsize_server src/match_server.cpp src/in_process.cpp src/detail/pacing.cpp
  src/detail/refbox_port.cpp)
add_library(midsize::server ALIAS midsize_server)
target_include_directories(midsize_server
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_server
  PUBLIC midsize::sim midsize::referee midsize::wire midsize::match midsize::net midsize::proto midsize::client
    midsize::groundtruth midsize::web
    Boost::headers
  PRIVATE spdlog::spdlog)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-server app/midsize_server_main.cpp)
  midsize_install_programs(midsize-server)
  target_link_libraries(midsize-server PRIVATE midsize::server midsize::cli spdlog::spdlog)
endif()
target_compile_definitions(midsize_server PRIVATE MIDSIZE_VERSION="${PROJECT_VERSION}")

midsize_install_library(midsize_server)
