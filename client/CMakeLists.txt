# midsize::client — the client side of the wire: connections and agent sessions.
find_package(Boost 1.74 REQUIRED)
add_library(midsize_client src/connection.cpp)
add_library(midsize::client ALIAS midsize_client)
target_include_directories(midsize_client PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_client PUBLIC midsize::proto PRIVATE Boost::headers)

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize-control app/midsize_control_main.cpp)
  midsize_install_programs(midsize-control)
  target_link_libraries(midsize-control PRIVATE midsize::client midsize::cli)
endif()

midsize_install_library(midsize_client)
