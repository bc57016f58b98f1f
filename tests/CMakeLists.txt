include(Catch)
add_executable(reach_tests
  main.cpp
  space/test_grid.cpp
  model/test_kernel.cpp
  sets/test_covering.cpp
  solve/test_hand_models.cpp
  solve/test_properties.cpp
  sim/test_monte_carlo.cpp
  io/test_spec_errors.cpp
  io/test_examples.cpp
  io/test_output.cpp
  io/test_grid_examples.cpp
  model/test_noise.cpp
  model/test_grid_model.cpp
  sets/test_state_set.cpp
  surveillance/test_geometry.cpp
  surveillance/test_evader.cpp
  surveillance/test_tasks.cpp
  io/test_example_pins.cpp
  io/test_schema.cpp
  build/test_memory_estimate.cpp
  plugin/test_loader.cpp
)
target_link_libraries(reach_tests PRIVATE reach::reach reach::surveillance Catch2::Catch2 reach_build_flags)
target_compile_definitions(reach_tests PRIVATE REACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REACH_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins")

# Plugin modules for the loader tests: the example plugin built from its out-of-tree source, and
# one module per way a plugin can be refused.
set(test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
function(reach_test_plugin target file_name)
  add_library(${target} MODULE ${ARGN})
  target_link_libraries(${target} PRIVATE reach::reach reach_build_flags)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${file_name}
                        LIBRARY_OUTPUT_DIRECTORY ${test_plugin_dir})
  add_dependencies(reach_tests ${target})
endfunction()
reach_test_plugin(test_plugin_example reach-plugin-example ${PROJECT_SOURCE_DIR}/plugins/example/triangular_noise.cpp)
foreach(bad no-entry abi duplicate throws)
  string(TOUPPER ${bad} upper)
  string(REPLACE "-" "_" upper ${upper})
  reach_test_plugin(test_plugin_bad_${upper} reach-plugin-bad-${bad} plugin/bad_plugins.cpp)
  target_compile_definitions(test_plugin_bad_${upper} PRIVATE REACH_BAD_${upper})
endforeach()
catch_discover_tests(reach_tests)
# Large examples (a 10^8-nonzero kernel): run in the release pass, not under the sanitizers.
add_test(NAME heavy_examples COMMAND reach_tests "[.heavy]")
set_tests_properties(heavy_examples PROPERTIES LABELS heavy)

# The command line, as a user runs it: exit codes and the key lines of output.
if(TARGET reach_cli)
  set(ex ${PROJECT_SOURCE_DIR}/examples/explicit)
  add_test(NAME cli.solve_corridor COMMAND reach_cli solve ${ex}/corridor.json)
  set_tests_properties(cli.solve_corridor PROPERTIES
    PASS_REGULAR_EXPRESSION "V_0\\(hall1\\) = 0\\.4900000000   mu_0 = go")
  add_test(NAME cli.check_gamble COMMAND reach_cli check ${ex}/gamble.json)
  set_tests_properties(cli.check_gamble PROPERTIES PASS_REGULAR_EXPRESSION "3 states, 2 actions, 4 rows")
  add_test(NAME cli.simulate_gamble COMMAND reach_cli simulate ${ex}/gamble.json --episodes 20000 --seed 3)
  set_tests_properties(cli.simulate_gamble PROPERTIES PASS_REGULAR_EXPRESSION "start: V_0 = 0\\.950000")
  add_test(NAME cli.solve_grid_writes_results
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli>
            -DSPEC=${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/thermostat-out
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_results.cmake)
  add_test(NAME cli.simulate_continuous COMMAND reach_cli simulate
           ${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json --episodes 2000 --seed 4)
  set_tests_properties(cli.simulate_continuous PROPERTIES
    PASS_REGULAR_EXPRESSION "on the continuous model.*\\(T = 20\\) in mode off: V_0 = 0\\.443659")
  add_test(NAME cli.check_grid COMMAND reach_cli check ${PROJECT_SOURCE_DIR}/examples/arch/bas4d_sigma_variance.json)
  set_tests_properties(cli.check_grid PROPERTIES
    PASS_REGULAR_EXPRESSION "3600 states, 8 actions, 28800 rows, about [0-9.e+]+ kernel nonzeros.*memory estimate")
  # A bad spec exits with code 3 and names file and pointer on stderr.
  add_test(NAME cli.spec_error_exit_code
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli>
            -DSPEC=${PROJECT_SOURCE_DIR}/tests/spec_errors/negative_horizon.json
            -DEXPECT_CODE=3 "-DEXPECT_TEXT=negative_horizon.json: at /objective/horizon"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  add_test(NAME cli.missing_file_exit_code
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli> -DSPEC=/nonexistent.json
            -DEXPECT_CODE=6 "-DEXPECT_TEXT=cannot read /nonexistent.json"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  add_test(NAME cli.usage_exit_code
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli> -DSPEC=--no-such-flag
            -DEXPECT_CODE=2 "-DEXPECT_TEXT=" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  # A failed solve leaves no result directory behind.
  add_test(NAME cli.failed_solve_writes_nothing
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli>
            -DSPEC=${PROJECT_SOURCE_DIR}/tests/spec_errors/row_sum_above_one.json
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/failed-out -DEXPECT_CODE=3
            "-DEXPECT_TEXT=probabilities sum to" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
endif()

# The JSON Schema of specs (docs/schema): examples validate, structural faults are rejected.
# Debian's python3 carries python3-jsonschema (scripts/install-deps.sh installs it).
find_program(REACH_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(REACH_SYSTEM_PYTHON)
  add_test(NAME schema.validate COMMAND ${REACH_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate.py)
  set_tests_properties(schema.validate PROPERTIES PASS_REGULAR_EXPRESSION " 0 failed")
endif()

# The main job in small: the four tasks, fewer episodes, no sweep, then the pictures.
if(TARGET reach_surveillance_tool AND REACH_SYSTEM_PYTHON)
  add_test(NAME surveillance.table_and_plots
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:reach_surveillance_tool> -DPYTHON=${REACH_SYSTEM_PYTHON}
            -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/surveillance-out
            -P ${CMAKE_CURRENT_SOURCE_DIR}/surveillance/table_and_plots.cmake)
  set_tests_properties(surveillance.table_and_plots PROPERTIES LABELS heavy)
endif()
