# midsize::planning — subgoal refinement (the seed's Ch. 5, App. C.3): free
# parameters of action sequences chosen to minimise the predicted time, by a
# genetic algorithm, by random sampling, or analytically on model trees'
# rule sets.
add_library(midsize_planning src/optimize.cpp src/rule_set.cpp src/sequence.cpp src/assertion.cpp)
add_library(midsize::planning ALIAS midsize_planning)
target_include_directories(midsize_planning PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_planning PUBLIC midsize::sim midsize::models)

midsize_install_library(midsize_planning)
