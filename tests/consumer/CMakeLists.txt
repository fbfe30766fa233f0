# A tiny outside project: links libdms exactly as another renderer would, from an installed prefix.
cmake_minimum_required(VERSION 3.22)
project(dms_consumer LANGUAGES CXX)
find_package(dms 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dms::dms)
# The example host of the source tree (DMS_EXAMPLE_SRC): a whole Dual-Matrix Sampling render and
# the exact reference, so the TBB- and CGAL-using code is linked and run from the package too.
if(DMS_EXAMPLE_SRC)
  add_executable(minimal_host "${DMS_EXAMPLE_SRC}")
  target_link_libraries(minimal_host PRIVATE dms::dms)
endif()
