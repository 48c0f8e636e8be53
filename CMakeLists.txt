cmake_minimum_required(VERSION 3.25)
project(midsize VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(MIDSIZE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MIDSIZE_BUILD_TESTS "Build the test suite" ON)
option(MIDSIZE_BUILD_BENCH "Build the benchmarks" ON)
option(MIDSIZE_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(cmake/midsize_options.cmake)
include(cmake/midsize_install.cmake)

find_package(box2d 2.4 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Protobuf 3.21 REQUIRED)
find_package(Threads REQUIRED)

# Where the shipped config (fields, robot types, matches) lives; the loader
# falls back to it when a match file names a preset.
set(MIDSIZE_CONFIG_DIR "${CMAKE_CURRENT_SOURCE_DIR}/config")

# in layer order (docs/architecture.md): each folder uses only those above it here
add_subdirectory(cli)
add_subdirectory(sim)
add_subdirectory(models)
add_subdirectory(proto)
add_subdirectory(net)
add_subdirectory(web)
add_subdirectory(referee)
add_subdirectory(groundtruth)
add_subdirectory(wire)
add_subdirectory(match)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(replay)
add_subdirectory(planning)
add_subdirectory(agents)
add_subdirectory(experiments)
add_subdirectory(python)

# the generated schema headers go with the libraries' own
install(DIRECTORY ${PROJECT_BINARY_DIR}/proto/gen/midsize/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/midsize
  FILES_MATCHING PATTERN "*.pb.h")
install(FILES ${PROJECT_BINARY_DIR}/groundtruth/gen/proto/ssl_vision.pb.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/midsize/config)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES agents/examples/minimal_bot.cpp agents/examples/CMakeLists.txt
  DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/minimal_bot)

# the package: find_package(midsize) finds the libraries and what they need
install(EXPORT midsizeTargets NAMESPACE midsize:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/midsize)
set(MIDSIZE_INSTALLED_CONFIG_DIR ${CMAKE_INSTALL_DATADIR}/midsize/config)
if(NOT MIDSIZE_SANITIZE)
  set(MIDSIZE_SANITIZE OFF)
endif()
configure_package_config_file(cmake/midsizeConfig.cmake.in ${PROJECT_BINARY_DIR}/midsizeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/midsize
  PATH_VARS MIDSIZE_INSTALLED_CONFIG_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/midsizeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/midsizeConfig.cmake ${PROJECT_BINARY_DIR}/midsizeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/midsize)

# a Debian package of the same install tree (cpack -G DEB)
set(CPACK_PACKAGE_NAME midsize)
set(CPACK_PACKAGE_VENDOR "midsize")
set(CPACK_PACKAGE_CONTACT "midsize developers <midsize@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "RoboCup mid-size match server and research toolkit")
set(CPACK_PACKAGE_INSTALL_DIRECTORY midsize)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the shared libraries the programs link, by dpkg-shlibdeps
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3-protobuf")  # the Python client's
include(CPack)

if(MIDSIZE_BUILD_BENCH AND NOT MIDSIZE_FUZZ)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(MIDSIZE_BUILD_TESTS OR MIDSIZE_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
