# Light clustering building blocks: LightSlice / exact irradiance estimators and matrix
# row-column sampling. TBB is linked only for tbb::task_arena in the determinism tests.
dms_add_test(test_light_clusters SOURCES test_light_clusters.cpp LIBS dms::dms TBB::tbb LABELS core)
dms_add_test(test_row_column_sampling SOURCES test_row_column_sampling.cpp LIBS dms::dms TBB::tbb LABELS core)
