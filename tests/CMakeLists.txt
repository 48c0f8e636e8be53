find_package(GTest REQUIRED)
include(GoogleTest)

add_library(midsize_test_support INTERFACE)
target_include_directories(midsize_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(midsize_test_support INTERFACE midsize::sim_testing)
target_compile_definitions(midsize_test_support INTERFACE
  MIDSIZE_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus"
  MIDSIZE_CONFIG_DIR="${MIDSIZE_CONFIG_DIR}")

if(NOT MIDSIZE_FUZZ)
  add_executable(midsize_sim_tests
    sim/match_loader_test.cpp
    sim/physics_test.cpp
    sim/perception_test.cpp
    sim/radio_test.cpp
    sim/determinism_test.cpp
    sim/command_test.cpp
    sim/assert_test.cpp
    sim/snapshot_test.cpp)
  target_link_libraries(midsize_sim_tests PRIVATE midsize::sim midsize_test_support
    GTest::gtest_main)
  gtest_discover_tests(midsize_sim_tests DISCOVERY_TIMEOUT 60)

  find_package(nlohmann_json 3 REQUIRED)
  # the learners: M5′ model trees, C4.5 decision trees, datasets; the WEKA cross-check
  add_executable(midsize_models_tests models/model_tree_test.cpp models/decision_tree_test.cpp
    models/weka_crosscheck_test.cpp)
  target_link_libraries(midsize_models_tests PRIVATE midsize::models GTest::gtest_main)
  target_include_directories(midsize_models_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/models)
  gtest_discover_tests(midsize_models_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  # the episode runner, Chapters 4 and 7 in small (with the WEKA cross-check on gathered episodes)
  add_executable(midsize_experiments_tests experiments/episodes_test.cpp experiments/ch7_test.cpp
    experiments/oracle_test.cpp experiments/series_test.cpp experiments/ch5_test.cpp experiments/ch6_test.cpp)
  target_link_libraries(midsize_experiments_tests PRIVATE midsize::experiments midsize::models
    midsize::agents midsize::replay nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(midsize_experiments_tests PRIVATE
    MIDSIZE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(midsize_experiments_tests midsize-replay)
  target_include_directories(midsize_experiments_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/models)
  gtest_discover_tests(midsize_experiments_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 400)
  # Chapters 7 and 4 in shards on GNU parallel's slots, merged, equal the whole runs; the Slurm script's shards
  add_test(NAME Chapters.ShardsOnGnuParallelMergeIntoTheWholeRunAndSlurmGivesEveryShardOnce
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/chapter_shards.sh $<TARGET_FILE:midsize-learn>
      ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/chapter_shards)
  set_tests_properties(Chapters.ShardsOnGnuParallelMergeIntoTheWholeRunAndSlurmGivesEveryShardOnce PROPERTIES TIMEOUT 600)

  # the match core, and the served, in-process and re-simulated match agreeing
  add_executable(midsize_match_tests match/match_core_test.cpp match/consistency_scenario_test.cpp)
  target_link_libraries(midsize_match_tests PRIVATE midsize::match midsize::agents midsize::replay
    midsize_test_support GTest::gtest_main)
  target_compile_definitions(midsize_match_tests PRIVATE
    MIDSIZE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(midsize_match_tests midsize-server midsize-agilo midsize-sparrow midsize-match)
  gtest_discover_tests(midsize_match_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 400)

  # the web monitor's endpoint on real sockets: the page, frames, the token, bad input
  add_executable(midsize_net_tests net/monitor_test.cpp)
  target_link_libraries(midsize_net_tests PRIVATE midsize::net midsize::web
    nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(midsize_net_tests PRIVATE MIDSIZE_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
  gtest_discover_tests(midsize_net_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  # the web monitor in a real headless Chromium (Debian's), driven by playwright-core
  # (npm, installed by scripts/bootstrap into tests/browser/node_modules)
  find_program(MIDSIZE_NODE node REQUIRED)
  set(browser_tests
    "live=Browser.ALiveMatchIsDrawnAndControlledWithTheTokenOnly"
    "viewers=Browser.EightPagesOnASyncMatchLoseNoCycleAndEndOnTheLastFrame"
    "replay=Browser.AReplayIsSeekableOnItsTimelineWithTheToken")
  foreach(entry IN LISTS browser_tests)
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 0 scenario)
    list(GET parts 1 name)
    add_test(NAME ${name}
      COMMAND ${MIDSIZE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/monitor_test.mjs ${scenario}
        ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/browser)
    # one at a time: a browser and a match of nine processes each
    set_tests_properties(${name} PROPERTIES TIMEOUT 300 RESOURCE_LOCK browser)
  endforeach()

  # the layering check reads docs/architecture.md's table and every library's includes
  add_executable(midsize_planning_tests planning/planning_test.cpp planning/assertion_test.cpp)
  target_link_libraries(midsize_planning_tests PRIVATE midsize::planning GTest::gtest_main)
  gtest_discover_tests(midsize_planning_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  add_executable(midsize_cli_tests cli/conventions_test.cpp)
  target_link_libraries(midsize_cli_tests PRIVATE midsize::cli GTest::gtest_main)
  target_include_directories(midsize_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(midsize_cli_tests PRIVATE
    MIDSIZE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" MIDSIZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(midsize_cli_tests midsize-server midsize-match midsize-agilo midsize-sparrow
    midsize-referee midsize-control midsize-replay midsize-groundtruth midsize-sim midsize-learn
    midsize-minimal-bot)
  if(TARGET midsize-bench)
    add_dependencies(midsize_cli_tests midsize-bench midsize-bench-client)
    target_compile_definitions(midsize_cli_tests PRIVATE MIDSIZE_HAVE_BENCH=1)
  endif()
  gtest_discover_tests(midsize_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  add_executable(midsize_layering_tests layering_test.cpp)
  target_link_libraries(midsize_layering_tests PRIVATE GTest::gtest)
  target_compile_definitions(midsize_layering_tests PRIVATE
    MIDSIZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(midsize_layering_tests DISCOVERY_TIMEOUT 60)
  # ... and fails, naming file and line, on a copy of sim/ given a wrong include
  add_test(NAME Layering.AWrongIncludeIsFoundAndNamed
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/support/layering_wrong_include.sh
      $<TARGET_FILE:midsize_layering_tests> ${PROJECT_SOURCE_DIR}
      ${CMAKE_CURRENT_BINARY_DIR}/layering_wrong_include)
  set_tests_properties(Layering.AWrongIncludeIsFoundAndNamed PROPERTIES PASS_REGULAR_EXPRESSION
    "sim/src/simulation.cpp:[0-9]+: sim includes .midsize/server/match_server.hpp. of server, which the table does not allow")

  add_executable(midsize_referee_tests referee/referee_test.cpp)
  target_link_libraries(midsize_referee_tests PRIVATE midsize::referee midsize_test_support
    GTest::gtest_main)
  gtest_discover_tests(midsize_referee_tests DISCOVERY_TIMEOUT 60)

  add_executable(midsize_agents_tests agents/time_model_test.cpp agents/kalman_test.cpp agents/action_models_test.cpp
    agents/team_test.cpp agents/time_model_check_test.cpp agents/failure_prediction_test.cpp agents/refinement_test.cpp)
  target_link_libraries(midsize_agents_tests PRIVATE midsize::agents midsize::server midsize_test_support
    GTest::gtest_main)
  gtest_discover_tests(midsize_agents_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  # the README's minimal bot, compiled and run against a real server
  add_executable(midsize-minimal-bot ${PROJECT_SOURCE_DIR}/agents/examples/minimal_bot.cpp)
  target_link_libraries(midsize-minimal-bot PRIVATE midsize::agents midsize::cli)
  add_executable(midsize_bots_scenario_tests agents/bots_scenario_test.cpp)
  target_link_libraries(midsize_bots_scenario_tests PRIVATE midsize::replay midsize::client midsize::proto
    midsize_test_support nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(midsize_bots_scenario_tests PRIVATE
    MIDSIZE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(midsize_bots_scenario_tests midsize-server midsize-agilo midsize-sparrow midsize-match
    midsize-minimal-bot)
  gtest_discover_tests(midsize_bots_scenario_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 400)

  add_executable(midsize_groundtruth_tests groundtruth/groundtruth_test.cpp)
  target_link_libraries(midsize_groundtruth_tests PRIVATE midsize::groundtruth midsize_test_support
    GTest::gtest_main)
  target_compile_definitions(midsize_groundtruth_tests PRIVATE
    MIDSIZE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(midsize_groundtruth_tests midsize-groundtruth)
  gtest_discover_tests(midsize_groundtruth_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  find_package(nlohmann_json 3 REQUIRED)
  add_executable(midsize_server_tests server/scenario_test.cpp server/frame_test.cpp
    server/in_process_test.cpp server/referee_scenario_test.cpp server/recording_scenario_test.cpp
    server/groundtruth_scenario_test.cpp server/monitor_port_test.cpp)
  target_link_libraries(midsize_server_tests PRIVATE midsize::server midsize::replay midsize::client
    midsize::proto midsize_test_support nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(midsize_server_tests PRIVATE
    MIDSIZE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(midsize_server_tests midsize-server midsize-referee midsize-replay)

  add_executable(midsize_replay_tests replay/log_test.cpp replay/eval_test.cpp)
  target_link_libraries(midsize_replay_tests PRIVATE midsize::replay midsize::server
    midsize_test_support GTest::gtest_main)
  gtest_discover_tests(midsize_replay_tests DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(midsize_server_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  # the Python client package (python/midsize) against a real server: every role,
  # the radio and telemetry, the example bot playing a match, the example observer
  find_program(MIDSIZE_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(MIDSIZE_SYSTEM_PYTHON)
    add_test(NAME Python.EveryRoleTheRadioAndTheExampleBotInARealMatch
      COMMAND ${MIDSIZE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/package_test.py
              ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_BINARY_DIR}/python ${PROJECT_SOURCE_DIR}/python/examples)
    set_tests_properties(Python.EveryRoleTheRadioAndTheExampleBotInARealMatch PROPERTIES TIMEOUT 300)
  endif()

  # cmake --install, the example bot built out of tree against the install, cpack -G DEB
  add_test(NAME Install.TheExampleBotBuildsOutOfTreeAgainstTheInstallAndPlaysAndADebIsMade
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/install_test)
  set_tests_properties(Install.TheExampleBotBuildsOutOfTreeAgainstTheInstallAndPlaysAndADebIsMade PROPERTIES TIMEOUT 900)

  # each fuzz target's body, run over its seed corpus with a plain driver
  foreach(target match_loader frame_decoder server_dispatch refbox_json log_reader radio_payload model_reader viewer_message)
    add_executable(midsize_fuzz_corpus_${target} fuzz/${target}_fuzz.cpp fuzz/corpus_driver.cpp)
    target_link_libraries(midsize_fuzz_corpus_${target} PRIVATE midsize::sim midsize::server
      midsize::replay midsize::agents midsize::models midsize_test_support)
    add_test(NAME fuzz_corpus.${target}
      COMMAND midsize_fuzz_corpus_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
  endforeach()
endif()

if(MIDSIZE_FUZZ)
  set(MIDSIZE_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs in the test suite")
  # `./midsize test` builds only this: the targets and the libraries they link, not the apps
  add_custom_target(midsize_fuzz_targets)
  foreach(target match_loader frame_decoder server_dispatch refbox_json log_reader radio_payload model_reader viewer_message)
    add_executable(midsize_fuzz_${target} fuzz/${target}_fuzz.cpp)
    target_compile_options(midsize_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(midsize_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(midsize_fuzz_${target} PRIVATE midsize::sim midsize::server
      midsize::replay midsize::agents midsize::models midsize_test_support)
    # new inputs go to a scratch corpus in the build tree; the seeds stay untouched
    add_test(NAME fuzz.${target}
      COMMAND sh -c "mkdir -p corpus_${target} && exec $<TARGET_FILE:midsize_fuzz_${target}> -max_total_time=${MIDSIZE_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=4096 corpus_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target}"
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    add_dependencies(midsize_fuzz_targets midsize_fuzz_${target})
  endforeach()
endif()
