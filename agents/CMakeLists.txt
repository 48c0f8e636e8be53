# midsize::agents — what the bots share: the time model and implicit
# coordination (work in progress: the bots themselves come next).
add_library(midsize_agents src/time_model.cpp src/kalman.cpp)
add_library(midsize::agents ALIAS midsize_agents)
target_include_directories(midsize_agents PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(midsize_agents PUBLIC midsize::proto Eigen3::Eigen)
