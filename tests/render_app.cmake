# dms_render end to end: outputs, stats, determinism per method, bad input, command-line misuse.
if(TARGET dms_render)
  dms_add_test(test_dms_render SOURCES test_dms_render.cpp LIBS dms::pbrt LABELS app TIMEOUT 600)
  target_compile_definitions(test_dms_render PRIVATE DMS_RENDER_EXE="$<TARGET_FILE:dms_render>"
    DMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_dms_render dms_render)
endif()
