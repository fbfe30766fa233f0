# An outside project that embeds the source tree with add_subdirectory (DMS_SOURCE_DIR). Only
# libdms is built by default then: Embree, OpenEXR, Ceres and GoogleTest must not be needed.
cmake_minimum_required(VERSION 3.22)
project(dms_subproject LANGUAGES CXX)
add_subdirectory("${DMS_SOURCE_DIR}" dms)
add_executable(consumer "${CMAKE_CURRENT_LIST_DIR}/../consumer/main.cpp")
target_link_libraries(consumer PRIVATE dms::dms)
foreach(t dms_pbrt dms_render dms_fit minimal_host)
  if(TARGET ${t})
    message(FATAL_ERROR "the subproject build defines ${t}: optional parts must default OFF")
  endif()
endforeach()
