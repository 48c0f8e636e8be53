# midsize::net — a TCP session with one bounded outgoing queue, under the
# match server's sessions, the RefBox ports and the replay player; and the
# web monitor's HTTP + WebSocket endpoint (Boost.Beast), under both too.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(midsize_net src/session.cpp src/listen.cpp src/monitor.cpp src/viewer_message.cpp)
add_library(midsize::net ALIAS midsize_net)
target_include_directories(midsize_net PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_net PUBLIC Boost::headers midsize::proto midsize::cli $<BUILD_INTERFACE:midsize::options>
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json)

midsize_install_library(midsize_net)
