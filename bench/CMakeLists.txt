find_package(nlohmann_json 3 REQUIRED)
add_executable(midsize-bench midsize_bench.cpp sim_suite.cpp net_suite.cpp groundtruth_suite.cpp bots_suite.cpp learn_suite.cpp planning_suite.cpp)
midsize_install_programs(midsize-bench)
# the sim suite times the perception module on its own, so it sees the core's internals
target_include_directories(midsize-bench PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
target_link_libraries(midsize-bench PRIVATE midsize::sim midsize::sim_testing midsize::match midsize::server midsize::replay midsize::groundtruth midsize::agents midsize::experiments midsize::models midsize::planning midsize::cli
  nlohmann_json::nlohmann_json spdlog::spdlog)
add_executable(midsize-bench-client bench_client_main.cpp)
midsize_install_programs(midsize-bench-client)
target_link_libraries(midsize-bench-client PRIVATE midsize::client midsize::cli)
add_dependencies(midsize-bench midsize-bench-client)
add_dependencies(midsize-bench midsize-match)
