# The posegraph smoke test: solves GRAPH with POSEGRAPH (--max-iterations MAX_ITERATIONS, and
# --init INIT when INIT is given) and checks its JSON summary line, so that the test fails when
# the solve does: the exit status is 0, the line parses as JSON (a non-finite cost printed as inf
# or nan does not), its init is INIT or, without INIT, the tool's default "chordal", initial_cost
# is positive, final_cost is non-negative and below initial_cost, the solver reports convergence
# and took at least one iteration.
#
#   cmake -DPOSEGRAPH=<exe> -DGRAPH=<file.g2o> -DMAX_ITERATIONS=<n> [-DINIT=chordal|file]
#         -P check_posegraph_summary.cmake
cmake_minimum_required(VERSION 3.21)

foreach(var POSEGRAPH GRAPH MAX_ITERATIONS)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_posegraph_summary: -D${var}=... is required")
  endif()
endforeach()

set(init_arguments "")
set(expected_init chordal)  # the tool's default start
if(DEFINED INIT)
  set(init_arguments --init "${INIT}")
  set(expected_init "${INIT}")
endif()

execute_process(
  COMMAND "${POSEGRAPH}" "${GRAPH}" --max-iterations "${MAX_ITERATIONS}" ${init_arguments}
  OUTPUT_VARIABLE summary ERROR_VARIABLE errors RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "posegraph exited with '${status}':\n${errors}")
endif()
message(STATUS "posegraph: ${summary}")

# A field of the summary, or a failure naming it.
function(summary_field name out)
  string(JSON value ERROR_VARIABLE problem GET "${summary}" ${name})
  if(problem)
    message(FATAL_ERROR "the summary has no readable '${name}' (${problem}):\n${summary}")
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

summary_field(initial_cost initial)
summary_field(final_cost final)
summary_field(converged converged)
summary_field(iterations iterations)
summary_field(termination termination)
summary_field(init init)

if(NOT init STREQUAL expected_init)
  message(FATAL_ERROR "the solve started from '${init}', expected '${expected_init}'")
endif()
if(NOT initial GREATER 0)
  message(FATAL_ERROR "initial_cost ${initial} is not positive")
endif()
if(final LESS 0 OR NOT final LESS initial)
  message(FATAL_ERROR "final_cost ${final} is not in [0, initial_cost ${initial})")
endif()
if(NOT converged)
  message(FATAL_ERROR "the solver did not converge: '${termination}'")
endif()
if(NOT iterations GREATER 0)
  message(FATAL_ERROR "iterations ${iterations}: no step was taken")
endif()
