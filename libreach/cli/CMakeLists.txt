# SPDX-License-Identifier: Apache-2.0
add_executable(reach_cli main.cpp commands.h solve_commands.cpp import_request.cpp export_command.cpp
                         plugin_check.cpp)
set_target_properties(reach_cli PROPERTIES OUTPUT_NAME reach)
target_link_libraries(reach_cli PRIVATE reach::reach CLI11::CLI11 reach_build_flags)
# The surveillance plugin is not linked: reach loads it at run time like any plugin (built with
# it, so that a build runs its examples).
if(TARGET reach_surveillance_plugin)
  add_dependencies(reach_cli reach_surveillance_plugin)
endif()
install(TARGETS reach_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
