find_package(GTest REQUIRED)
include(GoogleTest)

add_library(midsize_test_support INTERFACE)
target_include_directories(midsize_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(midsize_test_support INTERFACE
  MIDSIZE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  MIDSIZE_CONFIG_DIR="${MIDSIZE_CONFIG_DIR}")

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize_sim_tests
    sim/match_loader_test.cpp
    sim/physics_test.cpp
    sim/perception_test.cpp
    sim/radio_test.cpp
    sim/determinism_test.cpp
    sim/command_test.cpp)
  target_link_libraries(midsize_sim_tests PRIVATE midsize::sim midsize_test_support
    GTest::gtest_main)
  gtest_discover_tests(midsize_sim_tests DISCOVERY_TIMEOUT 60)

  add_executable(midsize_server_tests server/scenario_test.cpp server/frame_test.cpp)
  target_link_libraries(midsize_server_tests PRIVATE midsize::client midsize::proto
    midsize_test_support GTest::gtest_main)
  target_compile_definitions(midsize_server_tests PRIVATE
    MIDSIZE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(midsize_server_tests midsize-server)
  gtest_discover_tests(midsize_server_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  # the fuzz target's body, run over its seed corpus with a plain driver
  add_executable(midsize_fuzz_corpus_match_loader fuzz/match_loader_fuzz.cpp fuzz/corpus_driver.cpp)
  target_link_libraries(midsize_fuzz_corpus_match_loader PRIVATE midsize::sim)
  add_test(NAME fuzz_corpus.match_loader
    COMMAND midsize_fuzz_corpus_match_loader ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/match_loader)
endif()

if(MIDSIZE_FUZZ)
  set(MIDSIZE_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs in the test suite")
  add_executable(midsize_fuzz_match_loader fuzz/match_loader_fuzz.cpp)
  target_compile_options(midsize_fuzz_match_loader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(midsize_fuzz_match_loader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(midsize_fuzz_match_loader PRIVATE midsize::sim)
  # new inputs go to a scratch corpus in the build tree; the seeds stay untouched
  add_test(NAME fuzz.match_loader
    COMMAND sh -c "mkdir -p corpus_match_loader && exec $<TARGET_FILE:midsize_fuzz_match_loader> -max_total_time=${MIDSIZE_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=4096 corpus_match_loader ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/match_loader"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
