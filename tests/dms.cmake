# Dual-Matrix Sampling (issue 6): camera clusters, the two passes, the JB baseline.
dms_add_test(test_camera_clusters SOURCES test_camera_clusters.cpp LIBS dms::dms LABELS core)
dms_add_test(test_dual_matrix SOURCES test_dual_matrix.cpp LIBS dms::dms LABELS core)
dms_add_test(test_jensen_buhler SOURCES test_jensen_buhler.cpp LIBS dms::dms LABELS core)
dms_add_test(test_front_door SOURCES test_front_door.cpp LIBS dms::dms LABELS core)
