# Host geometry / lighting / rendering suites (pbrt_integration: Embree, camera, lights, VPLs,
# rendering of closed-form scenes). Label "host"; each runs in a few seconds.
if(TARGET dms_pbrt)
  foreach(_t camera embree lights vpls render)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.cpp")
      dms_add_test(test_${_t} SOURCES test_${_t}.cpp LIBS dms::pbrt dms::dms LABELS host TIMEOUT 120)
    endif()
  endforeach()
endif()
