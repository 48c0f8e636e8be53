# midsize::cli — the one command-line convention of every midsize program:
# --version, exit codes, --server HOST:PORT, option-parser errors as bad
# usage, progress lines for long work. Below everything; needs only CLI11.
add_library(midsize_cli src/cli.cpp src/progress.cpp)
add_library(midsize::cli ALIAS midsize_cli)
target_include_directories(midsize_cli PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_cli PUBLIC CLI11::CLI11)
target_compile_definitions(midsize_cli PRIVATE MIDSIZE_VERSION="${PROJECT_VERSION}")

midsize_install_library(midsize_cli)
