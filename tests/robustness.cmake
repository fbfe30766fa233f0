# Robustness (issue 8): NaN/Inf guards of every libdms method, and the fuzzers' kept crashers and
# seed corpus replayed in the default suite.
dms_add_test(test_nonfinite SOURCES test_nonfinite.cpp LIBS dms::dms LABELS core TIMEOUT 120)
if(TARGET dms_pbrt)
  dms_add_test(test_fuzz_regressions SOURCES test_fuzz_regressions.cpp LIBS dms::pbrt
    LABELS core TIMEOUT 120)
endif()
