# SPDX-License-Identifier: Apache-2.0
add_executable(reach_bench surveillance_bench.cpp)
target_link_libraries(reach_bench PRIVATE reach::surveillance benchmark::benchmark reach_build_flags)
target_compile_definitions(reach_bench PRIVATE REACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# PRISM explicit import speed (docs/interchange.md): not Google Benchmark, since one run reads
# 780 MB; it prints medians of 3 runs per thread count.
add_executable(reach_import_bench import_bench.cpp)
target_link_libraries(reach_import_bench PRIVATE reach::reach reach_build_flags)
# Sweeps, factored kernels and kernel building (docs/performance.md; run by scripts/bench.sh).
add_executable(reach_kernel_bench kernel_bench.cpp)
target_link_libraries(reach_kernel_bench PRIVATE reach::reach benchmark::benchmark reach_build_flags)
target_compile_definitions(reach_kernel_bench PRIVATE REACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Interval bounds beside the grid solve (docs/bounds.md; run by scripts/bench.sh).
add_executable(reach_bounds_bench bounds_bench.cpp)
target_link_libraries(reach_bounds_bench PRIVATE reach::reach benchmark::benchmark reach_build_flags)
target_compile_definitions(reach_bounds_bench PRIVATE REACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(reach_kernel_bench PRIVATE OpenMP::OpenMP_CXX)
endif()
