# Installs the build tree into a scratch prefix, then configures, builds and runs the consumer
# project against it with find_package(dms CONFIG REQUIRED).
set(prefix "${DMS_WORK_DIR}/prefix")
file(REMOVE_RECURSE "${DMS_WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install "${DMS_BUILD_DIR}" --prefix "${prefix}")
run(${CMAKE_COMMAND} -S "${DMS_CONSUMER_SRC}" -B "${DMS_WORK_DIR}/build" -G "${DMS_GENERATOR}"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build "${DMS_WORK_DIR}/build")
run("${DMS_WORK_DIR}/build/consumer")
