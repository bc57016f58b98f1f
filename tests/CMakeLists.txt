# SPDX-License-Identifier: Apache-2.0
include(Catch)
find_package(Boost 1.74 REQUIRED)
# One test binary per component: reach_tests (libreach; it loads the plugins a spec names from
# the build tree, as the reach command does), surveillance_tests (the plugin, linked) and
# devices_tests (the camera hardware interface).
add_executable(reach_tests
  main.cpp
  space/test_grid.cpp
  model/test_kernel.cpp
  model/test_kernel_operator.cpp
  sets/test_covering.cpp
  solve/test_hand_models.cpp
  solve/test_fused_sweep.cpp
  solve/test_properties.cpp
  solve/test_thread_limits.cpp
  sim/test_monte_carlo.cpp
  spec/test_spec_errors.cpp
  examples/test_examples.cpp
  output/test_output.cpp
  examples/test_grid_examples.cpp
  model/test_noise.cpp
  model/test_grid_model.cpp
  model/test_factored_kernel.cpp
  model/test_parallel_build.cpp
  model/test_axis_cache.cpp
  model/test_axis_list_table.cpp
  sets/test_state_set.cpp
  sets/test_named_sets.cpp
  examples/test_example_pins.cpp
  spec/test_schema.cpp
  assemble/test_memory_estimate.cpp
  assemble/test_random_sources.cpp
  assemble/test_declared_defaults.cpp
  plugin/test_loader.cpp
  plugin/test_conformance.cpp
  examples/test_regressions.cpp
  fuzz/test_fuzz_regressions.cpp
  fuzz/test_explicit_regressions.cpp
  solve/test_unbounded.cpp
  interchange/test_prism_files.cpp
  interchange/test_export.cpp
  interchange/test_property.cpp
  interchange/test_matrix_market.cpp
  expr/test_expression_bounds.cpp
  bounds/test_interval_factor.cpp
  sets/test_covering_range.cpp
  bounds/test_interval_bounds.cpp
  bounds/test_bounds_soundness.cpp
)
target_link_libraries(reach_tests PRIVATE reach::reach Catch2::Catch2 Boost::headers
                      reach_build_flags)
set(test_definitions REACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                     REACH_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins"
                     REACH_TEST_BUILD_PLUGIN_DIR="${REACH_PLUGIN_OUTPUT_DIR}")
target_compile_definitions(reach_tests PRIVATE ${test_definitions})
if(TARGET reach_surveillance_plugin)
  add_dependencies(reach_tests reach_surveillance_plugin)  # loaded by the specs that name it
endif()
# The sanitizer pass of scripts/test.sh compiles the tests in batches (a third of its build time
# went to parsing Catch2, Eigen and nlohmann-json once per file); the release build keeps one
# translation unit per file, so each still includes what it uses.
option(REACH_UNITY_TESTS "Compile the test files in unity batches" OFF)
set(test_binaries reach_tests)
if(TARGET reach_surveillance)
  add_executable(surveillance_tests main.cpp surveillance/test_geometry.cpp
                 surveillance/test_evader.cpp surveillance/test_evader_density.cpp
                 surveillance/test_tasks.cpp)
  target_link_libraries(surveillance_tests PRIVATE reach::reach reach::surveillance Catch2::Catch2
                        reach_build_flags)
  target_compile_definitions(surveillance_tests PRIVATE ${test_definitions}
                             REACH_TEST_LINKS_SURVEILLANCE=1)
  list(APPEND test_binaries surveillance_tests)
endif()
if(TARGET reach_surveillance_devices)
  add_executable(devices_tests main.cpp devices/test_pelco_d.cpp devices/test_pelco_d_device.cpp
                 devices/test_onvif_auth.cpp devices/test_onvif_messages.cpp
                 devices/test_onvif_loopback.cpp devices/test_controller.cpp
                 devices/test_safe_device.cpp devices/test_stopping.cpp
                 devices/test_fault_injection.cpp devices/test_onvif_strict.cpp
                 devices/test_onvif_presets.cpp devices/test_onvif_tls.cpp
                 devices/test_onvif_spaces.cpp devices/test_ws_discovery.cpp
                 devices/test_dead_reckoning.cpp devices/test_pan_wrap.cpp
                 devices/test_serial_budget.cpp devices/test_onvif_property.cpp)
  target_link_libraries(devices_tests PRIVATE reach::reach reach::surveillance
                        reach::surveillance_devices Catch2::Catch2 reach_build_flags)
  target_compile_definitions(devices_tests PRIVATE ${test_definitions}
                             REACH_TEST_LINKS_SURVEILLANCE=1)
  list(APPEND test_binaries devices_tests)
  # 200 seeded fault-injection runs in real time (about a minute).
  add_test(NAME devices.fault_injection COMMAND devices_tests "[.faults]")
  set_tests_properties(devices.fault_injection PROPERTIES LABELS heavy TIMEOUT 600)
endif()
foreach(binary ${test_binaries})
  if(REACH_UNITY_TESTS)
    set_target_properties(${binary} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  catch_discover_tests(${binary})
endforeach()

# Plugin modules for the loader and conformance tests, made with reach_add_plugin as any plugin:
# the example plugin built from its out-of-tree source, one module per way a plugin can be
# refused, and one that loads but breaks the contract (reach plugin-check must fail it).
set(test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
function(reach_test_plugin target name)
  reach_add_plugin(${name} SOURCES ${ARGN} TARGET ${target} OUTPUT_DIRECTORY ${test_plugin_dir}
                   NO_INSTALL)
  target_link_libraries(${target} PRIVATE reach_build_flags)
  add_dependencies(reach_tests ${target})
endfunction()
reach_test_plugin(test_plugin_example example ${PROJECT_SOURCE_DIR}/plugins/example/triangular_noise.cpp)
foreach(bad no-entry abi duplicate throws device)
  string(TOUPPER ${bad} upper)
  string(REPLACE "-" "_" upper ${upper})
  reach_test_plugin(test_plugin_bad_${upper} bad-${bad} plugin/bad_plugins.cpp)
  target_compile_definitions(test_plugin_bad_${upper} PRIVATE REACH_BAD_${upper})
endforeach()
reach_test_plugin(test_plugin_broken broken plugin/broken_plugin.cpp)
# Large examples (a 10^8-nonzero kernel): run in the release pass, not under the sanitizers.
add_test(NAME heavy_examples COMMAND reach_tests "[.heavy]")
set_tests_properties(heavy_examples PROPERTIES LABELS heavy)

# The camera tools as people use them (loopback and pseudo-terminals only): reach-ptz against
# the published Pelco-D vectors and its pty simulator; the ONVIF simulator driven by the npm
# client onvif@0.8.3 (installed into the build tree by the script) and by the C++ client;
# The factored kernel's example against an independent NumPy solve (bench/numpy_cube3d.py).
add_test(NAME model.factored_numpy
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/model/factored_numpy.sh $<TARGET_FILE:reach_cli>
          ${PROJECT_SOURCE_DIR})

# reach-surveillance accuracy: its rows, and the reference compared with itself.
if(TARGET reach_surveillance_tool)
  add_test(NAME surveillance.accuracy_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/surveillance/accuracy_cli.sh
            $<TARGET_FILE:reach_surveillance_tool> ${PROJECT_SOURCE_DIR})
endif()

# reach-surveillance run with every way a run can end.
if(TARGET reach_ptz)
  add_test(NAME devices.reach_ptz_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/devices/reach_ptz_cli.sh $<TARGET_FILE:reach_ptz>)
  add_test(NAME devices.onvif_npm_client
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/devices/onvif_npm.sh $<TARGET_FILE:reach_ptz>
            ${CMAKE_BINARY_DIR}/npm-onvif)
  # HTTPS (certificate checked, ca=, insecure=1) and presets/home through reach-ptz.
  add_test(NAME devices.onvif_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/devices/onvif_cli.sh $<TARGET_FILE:reach_ptz>)
  add_test(NAME devices.surveillance_run
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/devices/surveillance_run.sh
            $<TARGET_FILE:reach_surveillance_tool> ${PROJECT_SOURCE_DIR})
  # SIGINT, SIGTERM and SIGHUP on a Pelco-D camera on a pty and on the ONVIF simulator.
  add_test(NAME devices.surveillance_signals
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/devices/surveillance_signals.sh
            $<TARGET_FILE:reach_surveillance_tool> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:reach_ptz>)
endif()

# The command line, as a user runs it: exit codes and the key lines of output.
if(TARGET reach_cli)
  set(ex ${PROJECT_SOURCE_DIR}/examples/explicit)
  add_test(NAME cli.solve_corridor
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;${ex}/corridor.json" -DEXPECT_CODE=0
            "-DEXPECT_STDOUT=V_0.hall1. = 0\\.4900000000   mu_0 = go\nV_0.hall2. = 0\\.7000000000   mu_0 = go"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.check_gamble
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;${ex}/gamble.json" -DEXPECT_CODE=0
            "-DEXPECT_STDOUT=3 states, 2 actions, 4 rows, 6 kernel nonzeros.*spec is valid"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # Simulation: exit code 0, V_0 by hand (0.95), and the simulated frequency within 4 standard
  # errors of it (the line's "difference" in units of the standard error).
  set(within_4se "difference [+-][0-3]\\.[0-9] s\\.e\\.")
  add_test(NAME cli.simulate_gamble
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;simulate;${ex}/gamble.json;--episodes;20000;--seed;3"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=start: V_0 = 0\\.950000   simulated 0\\.9[0-9]+ \\+- 0\\.00[0-9]+ \\([0-9]+/20000\\)   ${within_4se}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.solve_grid_writes_results
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli>
            -DSPEC=${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/thermostat-out
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_results.cmake)
  # The command line's --values and --no-policy: the spec's output settings, in its vocabulary.
  add_test(NAME cli.solve_first_stage_no_policy
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli>
            -DSPEC=${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/thermostat-first-stage "-DARGS=--values;first_stage;--no-policy"
            -DEXPECT_ROWS=1 -DEXPECT_POLICY=OFF
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_results.cmake)
  # The continuous system against the grid's V_0: the gridding error of this example is well
  # below one standard error at 2000 episodes (test_grid_examples.cpp bounds it with a grid twice
  # as fine), so each report state must agree within 4 standard errors.
  add_test(NAME cli.simulate_continuous
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;simulate;${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json;--episodes;2000;--seed;4"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=on the continuous model\n.T = 20. in mode off: V_0 = 0\\.443659 .* ${within_4se}\n.T = 20. in mode on: V_0 = 0\\.470311 .* ${within_4se}\n.T = 21. in mode off: V_0 = 0\\.460192 .* ${within_4se}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.check_grid
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;${PROJECT_SOURCE_DIR}/examples/arch/bas4d_sigma_variance.json"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=3600 states, 8 actions, 28800 rows, about [0-9.e+]+ kernel nonzeros.*memory estimate"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # Plugins: reach loads them at run time and never links them.
  set(run ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  if(TARGET reach_surveillance_plugin)
    set(surveillance_module $<TARGET_FILE:reach_surveillance_plugin>)
  endif()
  add_test(NAME cli.reach_does_not_link_plugins
           COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli> -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/no_plugin_linked.cmake)
  if(TARGET reach_surveillance_plugin)
    # The surveillance spec names its plugin; reach finds it in the build tree (last on the path).
    add_test(NAME cli.solve_loads_surveillance_plugin
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;${PROJECT_SOURCE_DIR}/examples/surveillance/track_1.json"
              "-DENV=REACH_PLUGIN_PATH=" -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0\\(\\(pan = -0.907571, tilt = 0.698132, zoom = 1\\)\\) = 0\\.0117388804" -P ${run})
  endif()
  # The example plugin, found through REACH_PLUGIN_PATH; 0.24 and 0.36 by hand (example.json).
  add_test(NAME cli.solve_example_plugin
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;${PROJECT_SOURCE_DIR}/plugins/example/example.json"
            "-DENV=REACH_PLUGIN_PATH=${CMAKE_CURRENT_BINARY_DIR}/plugins" -DEXPECT_CODE=0
            "-DEXPECT_STDOUT=V_0\\(\\(x = 0.5\\)\\) = 0\\.2400000000   mu_0 = right\n.*V_0\\(\\(x = 1.5\\)\\) = 0\\.3600000000" -P ${run})
  # reach plugin-check: the example plugin passes with its samples; the broken plugin fails the
  # checks it breaks, with exit code 7 (docs/cli.md).
  add_test(NAME cli.plugin_check_example
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;plugin-check;$<TARGET_FILE:test_plugin_example>;--samples;${PROJECT_SOURCE_DIR}/plugins/example/samples.json"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=PASS  noise/triangular    noise-rows .*plugin-check example: 1 type, 10 passed, 0 failed, 0 skipped" -P ${run})
  add_test(NAME cli.plugin_check_broken_exit_code
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;plugin-check;$<TARGET_FILE:test_plugin_broken>;--samples;${CMAKE_CURRENT_SOURCE_DIR}/plugin/broken_samples.json"
            -DEXPECT_CODE=7 "-DEXPECT_STDOUT=FAIL  set/hidden_coin +random-leaves +asked ctx.random_source.. for leaf 3.*plugin-check broken: 7 types, [0-9]+ passed, 10 failed, 1 skipped" -P ${run})
  if(TARGET reach_surveillance_plugin)
    add_test(NAME cli.plugin_check_surveillance
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;plugin-check;${surveillance_module};--samples;${PROJECT_SOURCE_DIR}/surveillance/samples.json"
              -DEXPECT_CODE=0 "-DEXPECT_STDOUT=PASS  set/visible +contains .*plugin-check surveillance: 2 types, 12 passed, 0 failed, 0 skipped" -P ${run})
  endif()
  # Plugin errors exit with code 7 and say which file and why.
  add_test(NAME cli.plugin_not_found_exit_code
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;${PROJECT_SOURCE_DIR}/plugins/example/example.json"
            "-DENV=REACH_PLUGIN_PATH=/nonexistent" -DEXPECT_CODE=7
            "-DEXPECT_STDERR=reach: plugin error: plugin 'example' not found: no reach-plugin-example.so in /nonexistent" -P ${run})
  # Issue 30: a truncated plugin library and a plugin name with '/' or '..' are exit 7.
  add_test(NAME cli.plugin_truncated_and_names
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plugin_truncated_and_names.sh $<TARGET_FILE:reach_cli>
                   $<TARGET_FILE:test_plugin_example> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/plugin-truncated)
  add_test(NAME cli.plugin_bad_abi_exit_code
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;--plugin;${CMAKE_CURRENT_BINARY_DIR}/plugins/reach-plugin-bad-abi.so;describe"
            -DEXPECT_CODE=7 "-DEXPECT_STDERR=was built for plugin ABI version 999" -P ${run})
  # describe/schema --all-plugins with refused plugins on the path (tests/plugins has five): the
  # others are still described, each refusal is a warning (issue 29: the command failed).
  add_test(NAME cli.describe_all_plugins_skips_refused
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;describe;--all-plugins;noise"
            "-DENV=REACH_PLUGIN_PATH=${CMAKE_CURRENT_BINARY_DIR}/plugins" -DEXPECT_CODE=0
            "-DEXPECT_STDOUT=triangular: symmetric triangular noise on \\[-a, a\\], independent per axis \\[example\\]"
            "-DEXPECT_STDERR=reach: warning: skipped plugin ${CMAKE_CURRENT_BINARY_DIR}/plugins/reach-plugin-bad-abi.so: " -P ${run})
  add_test(NAME cli.device_error_exit_code
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;--plugin;${CMAKE_CURRENT_BINARY_DIR}/plugins/reach-plugin-bad-device.so;solve;${CMAKE_CURRENT_SOURCE_DIR}/cli/device_error.json;-o;${CMAKE_CURRENT_BINARY_DIR}/device-error-out"
            -DEXPECT_CODE=8 "-DEXPECT_STDERR=reach: device error: camera at 192.0.2.7:5000 does not answer" -P ${run})
  # (The committed files are those of the default build: every plugin, UMFPACK.)
  if(TARGET reach_surveillance_plugin AND REACH_WITH_UMFPACK)
    # The JSON Schema and the type reference are generated from the registry; stale copies fail.
    add_test(NAME schema.up_to_date
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;--plugin;${surveillance_module};schema"
              -DEXPECT_CODE=0 -DCOMPARE_FILE=${PROJECT_SOURCE_DIR}/docs/schema/reach-spec.schema.json -P ${run})
    add_test(NAME docs.types_up_to_date
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;--plugin;${surveillance_module};describe;--markdown"
              -DEXPECT_CODE=0 -DCOMPARE_FILE=${PROJECT_SOURCE_DIR}/docs/types.md -P ${run})
  endif()
  # reach solve --bounds prints the bounds beside the grid value (docs/bounds.md).
  add_test(NAME cli.solve_bounds
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json;--bounds"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0\\(\\(T = 20\\) in mode off\\) = 0\\.4436594234   V_0 ∈ \\[0\\.[0-9]+, 0\\.[0-9]+\\].*policy certified for the lower bound"
            -P ${run})
  add_test(NAME cli.describe_set_box
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;describe;set;box" -DEXPECT_CODE=0
            "-DEXPECT_STDOUT=set \"box\" \\(builtin\\).*bounds: an object, required" -P ${run})
  # A bad spec exits with code 3 and names file and pointer on stderr.
  # Imported models, as a tool author types them (values by hand: tests/interchange).
  set(fx ${PROJECT_SOURCE_DIR}/tests/interchange/fixtures)
  add_test(NAME cli.solve_prism_bounded
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;Pmax=? [ \"safe\" U<=9 \"target\" ]"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=horizon N = 9.*V_0.0. = 0\\.6678493750   mu_0 = b"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.solve_prism_unbounded
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;Pmin=? [ \"safe\" U \"target\" ];--solver;interval_iteration;--precision;1e-10"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=horizon N = unbounded.*V_0.0. = 0\\.1000000000.*interval_iteration: [0-9]+ iterations"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.precision_needs_interval_iteration
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;Pmax=? [ F \"target\" ];--solver;policy_iteration;--precision;1e-9"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=--precision is a setting of --solver interval_iteration, not policy_iteration"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_format_error_exit_code
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${PROJECT_SOURCE_DIR}/tests/interchange/bad/missing_state.tra;--property;Pmax=? [ F<=3 \"init\" ]"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=missing_state.tra:3:1: expected state 0, choice 0 or 1"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.property_error_exit_code
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;Pmax=? [ F<=3 goal ]"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=--property:1:15: expected a state formula"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # P>=p: the states where Pmin meets it (PRISM's meaning; Pmin F<=9 is [0.56953279, 0.2, 1,
  # 0.959646393, 0] in docs' reference, Pmax [0.96922287, 1 - 0.5^9, 1, 1 - 0.7^9, 0] by hand).
  add_test(NAME cli.prism_bound_satisfying_states
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;P>=0.5 [ F<=9 \"target\" ]"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=optimize min.*V_0.0. = 0\\.5695327900.*holds \\(Pmin >=0\\.5\\) in 3 of 5 states: 0 2 3\n"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_upper_bound_parenthesised_path
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;P<=0.97 [ (F<=9 \"target\") ]"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=optimize max.*holds \\(Pmax <=0\\.97\\) in 3 of 5 states: 0 3 4\n"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.interval_iteration_states_precision
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;Pmin=? [ \"safe\" U \"target\" ];--solver;interval_iteration"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=interval iteration stops at precision 1e-06 \\(the default; --precision sets it\\)"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # X: the mass moving into "safe" = {0, 1, 4} in one step, by hand: max 0.9 (b), min 0.5 (a);
  # as Pmin: 0.5, 0.5, 0, 0, 1.
  add_test(NAME cli.prism_next_operator
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;Pmax=? [ X \"safe\" ]"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0.0. = 0\\.9000000000   mu_0 = b"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_next_bound
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;P>=0.5 [ X \"safe\" ]"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0.0. = 0\\.5000000000.*holds \\(Pmin >=0\\.5\\) in 3 of 5 states: 0 1 4\n"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.property_reward_refused
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;R=? [ F \"target\" ]"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=--property:1:1: reward properties (R=? [ ... ]) are not supported"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_unknown_label
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/tiny.tra;${fx}/tiny.lab;--property;Pmax=? [ F \"goal\" ]"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=unknown label 'goal' (the model declares: init, safe, target)"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # PRISM users' files (issue 30): header counts against the file size, PRISM's sum tolerance,
  # deficits on unbounded properties, check without a property, label names that are not text.
  set(bad ${PROJECT_SOURCE_DIR}/tests/interchange/bad)
  add_test(NAME cli.prism_header_exceeds_file
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;--prism;${bad}/header_exceeds_file.tra"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=header_exceeds_file.tra:1:23: the header declares 1000000000 transitions"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # Under a 1 GiB address-space limit, which the sanitizers' shadow memory does not fit in.
  if(NOT REACH_SANITIZE AND NOT REACH_FUZZ)
    add_test(NAME cli.prism_header_limits
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/prism_header_limits.sh $<TARGET_FILE:reach_cli>
              ${CMAKE_CURRENT_BINARY_DIR}/prism-header-limits)
  endif()
  add_test(NAME cli.prism_default_sum_tolerance
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/thirds.tra;${fx}/thirds.lab;--property;Pmax=? [ F<=1 \"safe\" ]"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0.0. = 1\\.0000000000" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_sum_tolerance_flag
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/thirds.tra;${fx}/thirds.lab;--property;Pmax=? [ F<=1 \"safe\" ];--sum-tolerance;1e-6"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=thirds.tra:2: the probabilities of state 0, choice 0 (lines 2-4) sum to 0.999999, expected 1 (within 1e-06"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_deficit_warning
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/leaky.tra;${fx}/leaky.lab;--property;Pmax=? [ G \"safe\" ]"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0.0. = 0\\.0000000000" "-DEXPECT_STDERR=use --normalize"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_deficit_normalized
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${fx}/leaky.tra;${fx}/leaky.lab;--property;Pmax=? [ G \"safe\" ];--normalize"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0.0. = 1\\.0000000000" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_deficit_summary
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/prism_deficit_summary.sh $<TARGET_FILE:reach_cli>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/prism-deficit-summary)
  add_test(NAME cli.check_prism_without_property
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;--prism;${fx}/tiny.tra;${fx}/tiny.lab"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=the model alone \\(no --property given.*5 states.*spec is valid"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.prism_label_invalid_utf8
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;--prism;${bad}/label_invalid_utf8.tra;${bad}/label_invalid_utf8.lab;--property;Pmax=? [ F<=1 \"init\" ];-q;-o;${CMAKE_CURRENT_BINARY_DIR}/prism-label-utf8"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=label_invalid_utf8.lab:1:10: the label name is not valid UTF-8"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.export_corridor
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;export;${ex}/corridor.json;-o;${CMAKE_CURRENT_BINARY_DIR}/export/corridor"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=labels encoding: 4 states, 6 choices, 8 transitions.*property: Pmax=\\? \\[ \"safe\" U<=2 \"target\" \\]"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # Matrix Market exports read back to the same V_0; exports killed at any moment leave whole
  # files only (issue 30; the second takes about 10 s: heavy).
  add_test(NAME cli.export_matrix_market_round_trip
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mm_round_trip.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mm-round-trip)
  # Model files named with non-UTF-8 bytes load; FIFOs and devices are refused (issue 30).
  add_test(NAME cli.import_odd_files
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/import_odd_files.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/import-odd-files)
  add_test(NAME cli.export_killed
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/export_killed.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/export-killed)
  set_tests_properties(cli.export_killed PROPERTIES LABELS heavy)
  add_test(NAME cli.spec_error_exit_code
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli>
            -DSPEC=${PROJECT_SOURCE_DIR}/tests/spec_errors/negative_horizon.json
            -DEXPECT_CODE=3 "-DEXPECT_TEXT=negative_horizon.json: at /objective/horizon"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  # reach check runs every refusal that needs no kernel (issue 29: it said "spec is valid").
  add_test(NAME cli.check_target_outside_random_safe
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;${PROJECT_SOURCE_DIR}/tests/spec_errors/grid_target_outside_random_safe.json"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=at /objective: problem: target is not inside the safe set at step 0, state 44: p_K = 1 > p_K' = 0.97"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.check_target_without_cell_centre
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;${PROJECT_SOURCE_DIR}/tests/spec_errors/grid_thin_target.json"
            -DEXPECT_CODE=3 "-DEXPECT_STDERR=contains no grid cell center"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.missing_file_exit_code
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli> -DSPEC=/nonexistent.json
            -DEXPECT_CODE=6 "-DEXPECT_TEXT=cannot read /nonexistent.json"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  # A directory is not a spec (issue 29: it was reported as invalid JSON at line 1).
  add_test(NAME cli.directory_exit_code
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli> -DSPEC=${PROJECT_SOURCE_DIR}/examples
            -DEXPECT_CODE=6 "-DEXPECT_TEXT=cannot read ${PROJECT_SOURCE_DIR}/examples: it is a directory, not a spec file"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  # Only regular files are specs, checked before open(): a FIFO blocked in open(), /dev/zero was
  # read without bound (issue 30). The size cap is 64 MiB unless --max-spec-size says otherwise.
  add_test(NAME cli.spec_fifo_refused
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=bash;-c;rm -f ${CMAKE_CURRENT_BINARY_DIR}/spec-fifo.json && mkfifo ${CMAKE_CURRENT_BINARY_DIR}/spec-fifo.json && exec timeout 60 $<TARGET_FILE:reach_cli> check ${CMAKE_CURRENT_BINARY_DIR}/spec-fifo.json"
            -DEXPECT_CODE=6 "-DEXPECT_STDERR=spec-fifo.json: it is a FIFO (named pipe), not a regular file"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.spec_device_refused
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;solve;/dev/zero"
            -DEXPECT_CODE=6 "-DEXPECT_STDERR=cannot read /dev/zero: it is a character device, not a regular file"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.spec_size_limit
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;--max-spec-size;1kb;${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json"
            -DEXPECT_CODE=6 "-DEXPECT_STDERR=over the limit of 1000 bytes for a spec file"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  add_test(NAME cli.spec_size_limit_raised
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:reach_cli>;check;--max-spec-size;2KiB;${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json"
            -DEXPECT_CODE=0 "-DEXPECT_STDOUT=spec is valid"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  # Issue 30: the memory guard sees RLIMIT_AS (the 14.5 GB factored kernel passed it under a
  # 2 GB cap, then aborted in an OpenMP region), and threads are capped by it (1000 aborted in
  # libgomp; V_0 as examples/grid/double_integrator.json solves it on any thread count). Not
  # under the sanitizers, whose shadow memory needs the address space.
  find_program(REACH_PRLIMIT prlimit)
  if(REACH_PRLIMIT AND NOT REACH_SANITIZE AND NOT REACH_FUZZ)
    add_test(NAME cli.memory_guard_rlimit_as
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=2000000000;$<TARGET_FILE:reach_cli>;solve;${CMAKE_CURRENT_SOURCE_DIR}/cli/memory/factored_many_inputs.json"
              -DEXPECT_CODE=3 "-DEXPECT_STDERR=factored_many_inputs.json: at /model: this problem needs about 14."
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    add_test(NAME cli.memory_guard_names_rlimit_as
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=2000000000;$<TARGET_FILE:reach_cli>;check;${CMAKE_CURRENT_SOURCE_DIR}/cli/memory/factored_many_inputs.json"
              -DEXPECT_CODE=3 "-DEXPECT_STDERR=GiB available (limited by RLIMIT_AS (ulimit -v))"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    add_test(NAME cli.threads_capped_by_rlimit_as
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=3000000000;$<TARGET_FILE:reach_cli>;solve;${CMAKE_CURRENT_SOURCE_DIR}/cli/memory/threads_1000.json"
              -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0\\(\\(x1 = -0.7, x2 = 0\\)\\) = 0.47493213"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    # Issue 30: OMP_NUM_THREADS (the default team size) and OMP_STACKSIZE went around the cap,
    # and libgomp aborted ("Thread creation failed"): 1000 default threads, or 4 with 2 GiB
    # stacks, under 3 GB.
    add_test(NAME cli.threads_capped_omp_num_threads
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=3000000000;$<TARGET_FILE:reach_cli>;solve;${CMAKE_SOURCE_DIR}/examples/grid/double_integrator.json;-o;${CMAKE_CURRENT_BINARY_DIR}/omp_num_threads_out"
              -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0\\(\\(x1 = -0.7, x2 = 0\\)\\) = 0.47493213"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    set_tests_properties(cli.threads_capped_omp_num_threads PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1000")
    add_test(NAME cli.threads_capped_omp_stacksize
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=3000000000;$<TARGET_FILE:reach_cli>;solve;${CMAKE_CURRENT_SOURCE_DIR}/cli/memory/threads_1000.json;-o;${CMAKE_CURRENT_BINARY_DIR}/omp_stacksize_out"
              -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0\\(\\(x1 = -0.7, x2 = 0\\)\\) = 0.47493213"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    set_tests_properties(cli.threads_capped_omp_stacksize PROPERTIES ENVIRONMENT "OMP_STACKSIZE=2G;OMP_NUM_THREADS=4")
    # The estimate counts what --values and --no-policy keep (issue 30: a --prism solve kept,
    # and was refused for, every value row and the policy): 100001 x 1000 x 8 B of values and
    # 100000 x 1000 x 4 B of policy are 1.12 GiB, over the 0.65 GiB an 800 MB cap leaves; the
    # first stage alone fits. V_0 = 1: 999 advances of probability 1/2 in 10^5 steps fail with
    # probability below 1e-1000 (a binomial tail, by hand).
    set(chain ${CMAKE_CURRENT_SOURCE_DIR}/cli/memory/chain1000)
    add_test(NAME cli.prism_estimate_counts_kept_values
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=800000000;$<TARGET_FILE:reach_cli>;solve;--prism;${chain}.tra;${chain}.lab;--property;Pmax=? [ F<=100000 \"goal\" ];--values;first_stage;--no-policy"
              -DEXPECT_CODE=0 "-DEXPECT_STDOUT=V_0\\(0\\) = 1.0000000000"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    # A factored kernel multiplied out (export, unbounded solvers) passes the guard first
    # (issue 30: bad_alloc, cube3d_factored.json's rows are 2.3e9 entries untruncated).
    add_test(NAME cli.export_factored_guarded
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=4000000000;$<TARGET_FILE:reach_cli>;export;${PROJECT_SOURCE_DIR}/examples/grid/cube3d_factored.json;--to;prism;-o;${CMAKE_CURRENT_BINARY_DIR}/export/cube3d_factored"
              -DEXPECT_CODE=4 "-DEXPECT_STDERR=export (labels encoding, factored kernel multiplied out) needs about"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    add_test(NAME cli.unbounded_factored_guarded
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=4000000000;$<TARGET_FILE:reach_cli>;check;${CMAKE_CURRENT_SOURCE_DIR}/cli/memory/cube3d_factored_unbounded.json"
              -DEXPECT_CODE=3 "-DEXPECT_STDERR=the unbounded solvers multiply the factored kernel out"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    # simulate --finite samples a factored kernel's rows factor by factor (nothing stored); the
    # V_0 it prints is the backward recursion's, as `reach solve` gives it for the example.
    add_test(NAME cli.simulate_finite_factored
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=4000000000;$<TARGET_FILE:reach_cli>;simulate;--finite;--episodes;2000;${PROJECT_SOURCE_DIR}/examples/grid/cube3d_factored.json"
              -DEXPECT_CODE=0 "-DEXPECT_STDOUT=on the finite model.*V_0 = 0.765216"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    # reach check takes the same two options, so that it estimates the solve that will run.
    add_test(NAME cli.check_estimate_counts_kept_values
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=800000000;$<TARGET_FILE:reach_cli>;check;--prism;${chain}.tra;${chain}.lab;--property;Pmax=? [ F<=100000 \"goal\" ];--values;first_stage;--no-policy"
              -DEXPECT_CODE=0 "-DEXPECT_STDOUT=policy 0.0 MiB.*spec is valid"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
    add_test(NAME cli.prism_estimate_all_values_refused
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${REACH_PRLIMIT};--as=800000000;$<TARGET_FILE:reach_cli>;solve;--prism;${chain}.tra;${chain}.lab;--property;Pmax=? [ F<=100000 \"goal\" ]"
              -DEXPECT_CODE=3 "-DEXPECT_STDERR=needs about 1.12 GiB (1000 states"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_command.cmake)
  endif()
  add_test(NAME cli.usage_exit_code
    COMMAND ${CMAKE_COMMAND} -DREACH=$<TARGET_FILE:reach_cli> -DSPEC=--no-such-flag
            -DEXPECT_CODE=2 "-DEXPECT_TEXT=" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  # Earlier results survive a failed run and runs killed at any moment (about 40 s: heavy).
  add_test(NAME cli.keeps_old_results
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/keeps_old_results.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/keeps-old-results)
  set_tests_properties(cli.keeps_old_results PROPERTIES LABELS heavy)
  # Issue 30: reach replaces only directories its marker describes; a spec writes only below the
  # current directory; a full stdout is exit 6; long and non-UTF-8 names are written.
  add_test(NAME cli.output_directory_rule
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/output_directory_rule.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/output-directory-rule)
  add_test(NAME cli.stdout_and_names
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/stdout_and_names.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/stdout-and-names)
  # Issue 30, second round: over-long names, "res/." and "-o .", and option values refused.
  add_test(NAME cli.output_names_and_dot
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/output_names_and_dot.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/output-names-and-dot)
  add_test(NAME cli.option_values_refused
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/option_values_refused.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/option-values-refused)
  # A run in another PID namespace keeps its staging directory (skipped without user namespaces).
  add_test(NAME cli.staging_other_namespace
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/staging_other_namespace.sh $<TARGET_FILE:reach_cli>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/staging-other-namespace)
  set_tests_properties(cli.staging_other_namespace PROPERTIES SKIP_RETURN_CODE 77)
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
  # The code's shape against docs/architecture.md (folder graph, file and function sizes), the
  # SPDX line of every source, and the plugin ABI's fingerprint against kPluginAbiVersion.
  add_test(NAME layering.folders_and_sizes
           COMMAND ${REACH_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py)
  add_test(NAME conventions.spdx
           COMMAND ${REACH_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_spdx.py)
  add_test(NAME plugin.abi_version
           COMMAND ${REACH_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plugin/check_abi.py)
  add_test(NAME schema.validate COMMAND ${REACH_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate.py)
endif()

# The main job in small: the four tasks, fewer episodes, no sweep, then the pictures.
if(TARGET reach_surveillance_tool AND REACH_SYSTEM_PYTHON)
  add_test(NAME surveillance.table_and_plots
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:reach_surveillance_tool> -DPYTHON=${REACH_SYSTEM_PYTHON}
            -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/surveillance-out
            -P ${CMAKE_CURRENT_SOURCE_DIR}/surveillance/table_and_plots.cmake)
  set_tests_properties(surveillance.table_and_plots PROPERTIES LABELS heavy)
endif()

# The C API from a plain C99 program (scripts/test.sh also builds it against the installed
# package through pkg-config).
add_executable(test_c_api c_api/test_c_api.c)
set_target_properties(test_c_api PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(test_c_api PRIVATE reach::reach_c m reach_build_flags)
# Under clang's UBSan a C link gets the sanitizer's C runtime only, without the C++ handlers the
# library needs; the C program is still compiled as C99 (and linked by a C toolchain in
# scripts/test.sh, from the installed package).
if(REACH_FUZZ)
  set_target_properties(test_c_api PROPERTIES LINKER_LANGUAGE CXX)
endif()
add_test(NAME c_api COMMAND test_c_api ${PROJECT_SOURCE_DIR}/examples/explicit/corridor.json
                                       ${CMAKE_CURRENT_SOURCE_DIR}/spec_errors/bad_objective_type.json
                                       ${PROJECT_SOURCE_DIR}/examples/grid/thermostat.json)
