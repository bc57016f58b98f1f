# SPDX-License-Identifier: Apache-2.0
# The reach executable must not link the surveillance plugin (it loads it at run time).
execute_process(COMMAND readelf -d ${REACH} RESULT_VARIABLE code OUTPUT_VARIABLE out)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "readelf failed on ${REACH}")
endif()
if(out MATCHES "surveillance")
  message(FATAL_ERROR "reach links a surveillance library:\n${out}")
endif()
if(NOT out MATCHES "libreach\\.so")
  message(FATAL_ERROR "reach does not link libreach (unexpected):\n${out}")
endif()
message(STATUS "reach's NEEDED entries name no plugin")
