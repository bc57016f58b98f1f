# SPDX-License-Identifier: Apache-2.0
# Bindings: the C API (always) and the Python module (where Python, NumPy and pybind11 are found).
add_subdirectory(c)
option(REACH_BUILD_PYTHON "Build the Python module (needs python3-dev, pybind11-dev)" ON)
# Not in the sanitizer and fuzzing builds: an instrumented module needs the sanitizer runtime
# preloaded into python3.
if(REACH_BUILD_PYTHON AND NOT REACH_SANITIZE AND NOT REACH_FUZZ)
  add_subdirectory(python)
endif()
