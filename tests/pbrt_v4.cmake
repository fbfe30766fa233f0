# Integrator "dms" inside pbrt-v4 (issue 17, pbrt_integration/pbrt-v4/README.md): builds pbrt-v4
# with scripts/build-pbrt-v4.sh from the tree in the environment variable PBRT_V4_SRC and compares
# it with dms_render. Heavy (it builds pbrt-v4); skipped with a message (return code 77) when
# PBRT_V4_SRC is not set.
if(TARGET dms_render)
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(Python3_Interpreter_FOUND)
    add_test(NAME pbrt_v4_integration
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pbrt_v4/pbrt_v4_test.py
              --dms-render $<TARGET_FILE:dms_render> --source-dir ${PROJECT_SOURCE_DIR}
              --work-dir ${CMAKE_CURRENT_BINARY_DIR}/pbrt_v4
              --shared-data "${DMS_SHARED_DATA_DIR}")
    set_tests_properties(pbrt_v4_integration PROPERTIES LABELS heavy TIMEOUT 7200
      SKIP_RETURN_CODE 77)
  endif()
endif()
