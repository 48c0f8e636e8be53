# midsize::net — a TCP session with one bounded outgoing queue, under the
# match server's sessions, the RefBox ports and the replay player.
find_package(Boost 1.74 REQUIRED)
add_library(midsize_net src/session.cpp)
add_library(midsize::net ALIAS midsize_net)
target_include_directories(midsize_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(midsize_net PUBLIC Boost::headers midsize::options)
