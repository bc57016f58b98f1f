# SPDX-License-Identifier: Apache-2.0
# Runs `reach-surveillance table` with few episodes and plots its output; checks the table rows
# and that one PNG per task was written.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${TOOL} table --examples ${SOURCE}/examples/surveillance --out ${OUT}
                        --episodes 2000 --no-sweep
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "table failed (${code}): ${err}")
endif()
foreach(task acquire_1 track_1 track_1_acquire_2 track_1_and_2)
  string(FIND "${out}" "${task} " pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "no row for ${task} in:\n${out}")
  endif()
endforeach()
execute_process(COMMAND ${PYTHON} ${SOURCE}/surveillance/plot_tasks.py ${OUT}
                RESULT_VARIABLE code OUTPUT_VARIABLE pout ERROR_VARIABLE perr)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "plotting failed (${code}): ${perr}")
endif()
foreach(task acquire_1 track_1 track_1_acquire_2 track_1_and_2)
  if(NOT EXISTS ${OUT}/${task}.png)
    message(FATAL_ERROR "missing ${OUT}/${task}.png")
  endif()
endforeach()
