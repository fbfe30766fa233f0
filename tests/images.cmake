# Image I/O (EXR, HDR, PFM, PNG), environment maps and sampling warps of the host
# (pbrt_integration). Label "host"; each runs in a few seconds.
if(TARGET dms_pbrt)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test_images.cpp")
    # libpng and OpenEXR: the tests decode what WriteImage wrote with the libraries themselves.
    dms_add_test(test_images SOURCES test_images.cpp
                 LIBS dms::pbrt dms::dms PNG::PNG OpenEXR::OpenEXR LABELS host TIMEOUT 120)
  endif()
  foreach(_t envmap sampling)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.cpp")
      dms_add_test(test_${_t} SOURCES test_${_t}.cpp LIBS dms::pbrt dms::dms LABELS host TIMEOUT 120)
    endif()
  endforeach()
endif()
