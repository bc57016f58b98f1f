# The surveillance plugin, built once as objects and linked two ways:
#   reach_surveillance          a shared library for programs that link it (reach-surveillance,
#                               the tests, the benchmarks) and call register_plugin() directly;
#   reach_surveillance_plugin   the module reach-plugin-surveillance.so that `reach` loads at run
#                               time, like any out-of-tree plugin (it depends on libreach only).
add_library(reach_surveillance_objects OBJECT
  src/camera_geometry.cpp
  src/evader.cpp
  src/visibility.cpp
  src/plugin.cpp
)
set_target_properties(reach_surveillance_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(reach_surveillance_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(reach_surveillance_objects PUBLIC reach::reach PRIVATE reach_build_flags)

add_library(reach_surveillance $<TARGET_OBJECTS:reach_surveillance_objects>)
add_library(reach::surveillance ALIAS reach_surveillance)
target_include_directories(reach_surveillance PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(reach_surveillance PUBLIC reach::reach PRIVATE reach_build_flags)
set_target_properties(reach_surveillance PROPERTIES VERSION ${PROJECT_VERSION}
                      SOVERSION ${REACH_SOVERSION})
install(TARGETS reach_surveillance EXPORT reachTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/reach DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_library(reach_surveillance_plugin MODULE src/plugin_entry.cpp)
target_link_libraries(reach_surveillance_plugin PRIVATE reach_surveillance_objects reach_build_flags)
set_target_properties(reach_surveillance_plugin PROPERTIES
  PREFIX "" OUTPUT_NAME reach-plugin-surveillance
  LIBRARY_OUTPUT_DIRECTORY ${REACH_PLUGIN_OUTPUT_DIR}
  INSTALL_RPATH "$ORIGIN/../..")
install(TARGETS reach_surveillance_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/reach/plugins)

if(REACH_BUILD_CLI)
  add_executable(reach_surveillance_tool tools/reach_surveillance.cpp)
  set_target_properties(reach_surveillance_tool PROPERTIES OUTPUT_NAME reach-surveillance)
  target_link_libraries(reach_surveillance_tool PRIVATE reach::surveillance CLI11::CLI11 reach_build_flags)
  install(TARGETS reach_surveillance_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
