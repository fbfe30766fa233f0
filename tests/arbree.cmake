# Arbree, Walter & Bala 2008 subsurface lightcuts baseline and the lightcuts light tree.
dms_add_test(test_arbree SOURCES test_arbree.cpp LIBS dms::dms LABELS core)
