# An outside project that embeds the source tree with add_subdirectory (DMS_SOURCE_DIR). Only
# libdms is built by default then: Embree, OpenEXR, Ceres, CLI11 and GoogleTest must not be needed
# (run_subproject_test.cmake makes them unfindable).
cmake_minimum_required(VERSION 3.22)
project(dms_subproject LANGUAGES CXX)
add_subdirectory("${DMS_SOURCE_DIR}" dms)
foreach(t dms_pbrt dms_render dms_fit minimal_host dms_support)
  if(TARGET ${t})
    message(FATAL_ERROR "the subproject build defines ${t}: optional parts must default OFF")
  endif()
endforeach()
# The trivial consumer and the example host, which renders through dms::Render (so the TBB- and
# CGAL-using code of the library is compiled, linked and run).
add_executable(consumer "${CMAKE_CURRENT_LIST_DIR}/../consumer/main.cpp")
target_link_libraries(consumer PRIVATE dms::dms)
add_executable(example_host "${DMS_SOURCE_DIR}/examples/minimal_host.cpp")
target_link_libraries(example_host PRIVATE dms::dms)
