# Single scattering (issue 13): the stage against closed forms of the single-scatter integral,
# determinism, every method adding the same term, skipped cases, NaN/Inf safety.
dms_add_test(test_single_scattering SOURCES test_single_scattering.cpp LIBS dms::dms LABELS core)
