# SPDX-License-Identifier: Apache-2.0
find_package(OpenMP COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(muparser 2.3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# UMFPACK (GPL) solves policy iteration's linear systems; without it, Eigen's SparseLU does
# (docs/api.md, "Licences"): a build with no GPL dependency.
option(REACH_WITH_UMFPACK "Policy iteration with SuiteSparse's UMFPACK (GPL); OFF: Eigen's SparseLU" ON)
if(REACH_WITH_UMFPACK)
  find_package(SuiteSparse 5 REQUIRED)  # cmake/FindSuiteSparse.cmake
endif()

add_library(reach
  src/core/error.cpp
  src/core/memory.cpp
  src/core/threads.cpp
  src/core/normal.cpp
  src/core/version.cpp
  src/model/kernel_operator.cpp
  src/model/sparse_stage.cpp
  src/expr/expression.cpp
  src/expr/expression_bounds.cpp
  src/space/axis.cpp
  src/space/product_space.cpp
  src/space/grid.cpp
  src/space/hybrid_space.cpp
  src/model/action_space.cpp
  src/model/transition_kernel.cpp
  src/model/kernel_builder.cpp
  src/model/noise.cpp
  src/model/gaussian_box.cpp
  src/model/correlated_rows.cpp
  src/model/dynamics.cpp
  src/model/axis_distribution.cpp
  src/model/axis_list_table.cpp
  src/model/grid_model.cpp
  src/model/contraction_layout.cpp
  src/model/factored_kernel.cpp
  src/model/factored_operator.cpp
  src/sets/composite_set.cpp
  src/sets/covering_function.cpp
  src/sets/covering_sequence.cpp
  src/sets/state_set.cpp
  src/model/grid_covering.cpp
  src/problem/reach_avoid_problem.cpp
  src/result/value_function.cpp
  src/result/solve_result.cpp
  src/solve/solver_settings.cpp
  src/solve/backward_recursion.cpp
  src/solve/unbounded.cpp
  src/solve/linear_system.cpp
  src/solve/graph_analysis.cpp
  src/solve/end_components.cpp
  src/bounds/interval_factor.cpp
  src/bounds/interval_abstraction.cpp
  src/bounds/interval_contraction.cpp
  src/bounds/plain_intervals.cpp
  src/bounds/covering_bounds.cpp
  src/bounds/interval_bounds.cpp
  src/sim/monte_carlo.cpp
  src/sim/continuous_simulation.cpp
  src/output/npy.cpp
  src/output/atomic_directory.cpp
  src/json/json_node.cpp
  src/json/read_helpers.cpp
  src/json/parameter.cpp
  src/plugin/registry.cpp
  src/plugin/loader.cpp
  src/plugin/model_definition.cpp
  src/plugin/conformance.cpp
  src/plugin/conformance_build.cpp
  src/plugin/conformance_kinds.cpp
  src/plugin/conformance_sets.cpp
  src/spec/reader.cpp
  src/spec/schema.cpp
  src/output/result_writer.cpp
  src/interchange/prism_explicit.cpp
  src/interchange/prism_transitions.cpp
  src/interchange/prism_chunks.cpp
  src/interchange/prism_writer.cpp
  src/interchange/prism_export.cpp
  src/interchange/matrix_market.cpp
  src/interchange/property.cpp
  src/builtin/models.cpp
  src/builtin/grid_model_spec.cpp
  src/builtin/imported_models.cpp
  src/builtin/dynamics.cpp
  src/builtin/noise.cpp
  src/builtin/sets.cpp
  src/builtin/solvers.cpp
  src/assemble/memory_estimate.cpp
  src/assemble/problem_builder.cpp
  src/pipeline.cpp
)
add_library(reach::reach ALIAS reach)
# SONAME (docs/api.md): the C++ ABI is not stable before 1.0, so every 0.MINOR release has its
# own (libreach.so.0.3); from 1.0 on, the major version alone.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(REACH_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(REACH_SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
set(REACH_SOVERSION ${REACH_SOVERSION} PARENT_SCOPE)
set_target_properties(reach PROPERTIES OUTPUT_NAME reach VERSION ${PROJECT_VERSION}
                      SOVERSION ${REACH_SOVERSION} POSITION_INDEPENDENT_CODE ON)
target_compile_features(reach PUBLIC cxx_std_20)
target_include_directories(reach PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(reach PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                      PRIVATE muparser::muparser Boost::headers OpenSSL::Crypto
                              ${CMAKE_DL_LIBS} Threads::Threads
                              $<BUILD_INTERFACE:reach_build_flags>)
# The build tree's plugin directory is the last place the loader looks (plugin/host.h), and only
# while this library runs from the build tree (issue 29: the installed one looked there too).
target_compile_definitions(reach PRIVATE REACH_VERSION="${PROJECT_VERSION}"
                           REACH_BUILD_PLUGIN_DIR="${REACH_PLUGIN_OUTPUT_DIR}"
                           REACH_BUILD_LIBRARY_DIR="$<TARGET_FILE_DIR:reach>")
if(REACH_WITH_UMFPACK)
  target_link_libraries(reach PRIVATE SuiteSparse::UMFPACK)
  target_compile_definitions(reach PRIVATE REACH_HAVE_UMFPACK=1)
endif()
if(OpenMP_CXX_FOUND)
  target_link_libraries(reach PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(reach PRIVATE REACH_HAVE_OPENMP=1)
endif()

install(TARGETS reach EXPORT reachTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/reach DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
