# SPDX-License-Identifier: Apache-2.0
# A project outside the tree that uses the installed libreach through find_package(reach).
cmake_minimum_required(VERSION 3.22)
project(reach_consumer LANGUAGES CXX)
find_package(reach 0.3 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE reach::reach)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${REACH_WERROR}>:-Werror>)
