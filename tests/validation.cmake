# Validation against the physics (issue 13, docs/validation.md).
# Default suite: the absolute slab check through dms_render (closed form of the diffusion model).
# Heavy: dms_render against Mitsuba 3 on the validation scenes (needs scripts/mitsuba-venv.sh;
# skipped with a message, return code 77, when the venv is absent).
if(TARGET dms_render)
  dms_add_test(test_validation SOURCES test_validation.cpp LIBS dms::pbrt LABELS app TIMEOUT 600)
  target_compile_definitions(test_validation PRIVATE DMS_RENDER_EXE="$<TARGET_FILE:dms_render>"
    DMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_validation dms_render)

  add_test(NAME validation_mitsuba
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/validate.sh --check --build ${PROJECT_BINARY_DIR}
            --out ${CMAKE_CURRENT_BINARY_DIR}/validation)
  set_tests_properties(validation_mitsuba PROPERTIES LABELS heavy TIMEOUT 7200
    SKIP_RETURN_CODE 77 ENVIRONMENT "DMS_SHARED_DATA_DIR=${DMS_SHARED_DATA_DIR}")
endif()
