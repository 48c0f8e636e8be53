# The minimal bot built on its own against an installed midsize:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/midsize/is/installed
#   cmake --build build
#   build/minimal_bot --server 127.0.0.1:28700 --team NAME --number N --token T
cmake_minimum_required(VERSION 3.25)
project(minimal_bot LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(midsize 0.1 REQUIRED)

add_executable(minimal_bot minimal_bot.cpp)
target_link_libraries(minimal_bot PRIVATE midsize::agents midsize::cli)
