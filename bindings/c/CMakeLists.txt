# SPDX-License-Identifier: Apache-2.0
# The C API: libreach_c.so, header reach.h, C99. Its SONAME follows the C ABI alone
# (REACH_C_API_VERSION in reach.h), not libreach's version: libreach_c.so.1 (docs/api.md).
file(STRINGS include/reach.h api_line REGEX "^#define REACH_C_API_VERSION ")
string(REGEX REPLACE "^#define REACH_C_API_VERSION ([0-9]+).*" "\\1" REACH_C_API_VERSION "${api_line}")
add_library(reach_c src/reach_c.cpp)
add_library(reach::reach_c ALIAS reach_c)
target_include_directories(reach_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(reach_c PUBLIC reach::reach PRIVATE reach_build_flags)
set_target_properties(reach_c PROPERTIES VERSION ${REACH_C_API_VERSION}.${PROJECT_VERSION_MINOR}.${PROJECT_VERSION_PATCH}
                      SOVERSION ${REACH_C_API_VERSION})
install(TARGETS reach_c EXPORT reachTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/reach.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
