# Surface samples, sample hierarchy, exact reference (issue 5).
dms_add_test(test_surface_samples SOURCES test_surface_samples.cpp LIBS dms::dms TBB::tbb LABELS core)
dms_add_test(test_hierarchy SOURCES test_hierarchy.cpp LIBS dms::dms TBB::tbb LABELS core)
dms_add_test(test_reference SOURCES test_reference.cpp LIBS dms::dms LABELS core)
