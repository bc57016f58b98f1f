# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (clang only): configure with -DREACH_FUZZ=ON and CXX=clang++; see
# scripts/fuzz.sh, which builds and runs them under ASan + UBSan.
add_executable(fuzz_spec fuzz_spec.cpp)
target_link_libraries(fuzz_spec PRIVATE reach::reach reach::surveillance reach_build_flags)
target_link_options(fuzz_spec PRIVATE -fsanitize=fuzzer)
add_executable(fuzz_explicit fuzz_explicit.cpp)
target_link_libraries(fuzz_explicit PRIVATE reach::reach reach_build_flags)
target_link_options(fuzz_explicit PRIVATE -fsanitize=fuzzer)
if(TARGET reach_surveillance_devices)
  add_executable(fuzz_devices fuzz_devices.cpp)
  target_link_libraries(fuzz_devices PRIVATE reach::reach reach::surveillance_devices
                        reach_build_flags)
  target_link_options(fuzz_devices PRIVATE -fsanitize=fuzzer)
endif()
