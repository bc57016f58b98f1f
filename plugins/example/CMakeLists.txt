# SPDX-License-Identifier: Apache-2.0
# An out-of-tree libreach plugin, built against the installed package:
#   cmake -S plugins/example -B build-example -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-example
#   REACH_PLUGIN_PATH=build-example reach solve plugins/example/example.json
cmake_minimum_required(VERSION 3.22)
project(reach_example_plugin LANGUAGES CXX)

find_package(reach CONFIG REQUIRED)

# A MODULE: loaded with dlopen, never linked. The file name must be reach-plugin-NAME.so for a
# spec's "plugin": "NAME" to find it on the search path.
add_library(reach_example_plugin MODULE triangular_noise.cpp)
target_link_libraries(reach_example_plugin PRIVATE reach::reach)
target_compile_features(reach_example_plugin PRIVATE cxx_std_20)
# GCC 12 warns about designated initializers that leave defaulted members out (bug 96868).
target_compile_options(reach_example_plugin PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(reach_example_plugin PROPERTIES PREFIX "" OUTPUT_NAME reach-plugin-example)
install(TARGETS reach_example_plugin LIBRARY DESTINATION lib/reach/plugins)
