# Scene-format parser (issue 4 scene part, issue 8 bad input; issue 15 pbrt-v4 scenes: test_pbrtv4): tokenizer, ParameterDictionary,
# directives, PLY, shapes, spectra -> sRGB, transforms, and every tests/bad_input case.
if(TARGET dms_pbrt)
  foreach(_t parser ply transform color pbrtv4)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.cpp")
      dms_add_test(test_${_t} SOURCES test_${_t}.cpp LIBS dms::pbrt dms::dms LABELS host TIMEOUT 120)
    endif()
  endforeach()
endif()
