# The harness of scripts/bench.sh (issue 14), never the study itself: the benchmark scenes are the
# output of their generator, and the whole pipeline (reference, sweeps, tables, plots) runs on one
# tiny problem (bench.sh --smoke: a 32x24 film, ~1500 surface samples, no Mitsuba; ~10-60 s).
# Both need a Python 3 with numpy and matplotlib and are skipped (77) without one.
if(TARGET dms_render)
  find_program(DMS_BENCH_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  add_test(NAME bench_scenes_up_to_date
    COMMAND sh -c "\"$0\" -c 'import numpy' 2>/dev/null || { echo 'skipped: no numpy'; exit 77; }; exec \"$0\" \"$1\" --check"
            ${DMS_BENCH_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/bench_scenes.py)
  set_tests_properties(bench_scenes_up_to_date PROPERTIES LABELS bench TIMEOUT 120 SKIP_RETURN_CODE 77)
  add_test(NAME bench_smoke
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/bench.sh --smoke --build ${PROJECT_BINARY_DIR}
            --out ${CMAKE_CURRENT_BINARY_DIR}/bench_smoke/results
            --work ${CMAKE_CURRENT_BINARY_DIR}/bench_smoke)
  set_tests_properties(bench_smoke PROPERTIES LABELS bench TIMEOUT 300 SKIP_RETURN_CODE 77
    ENVIRONMENT "DMS_BENCH_PYTHON=${DMS_BENCH_PYTHON}")
endif()
