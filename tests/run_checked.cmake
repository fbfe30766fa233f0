# run(<command> <args>...): runs a command from a CMake script (-P) and stops with its exit code
# and command line if it fails. Shared by the package tests (consumer/, subproject/).
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
