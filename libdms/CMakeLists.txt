# libdms: the renderer-agnostic core. Knows nothing about Embree, OpenEXR or scene files; its
# public headers (include/dms/) expose only the standard library.
configure_file(include/dms/version.h.in "${CMAKE_CURRENT_BINARY_DIR}/include/dms/version.h" @ONLY)

# One .cpp per concept of the paper; new files are picked up on the next configure.
file(GLOB DMS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
file(GLOB DMS_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/include/dms/*.h")

add_library(dms ${DMS_SOURCES} ${DMS_HEADERS})
add_library(dms::dms ALIAS dms)
target_compile_features(dms PUBLIC cxx_std_20)
target_include_directories(dms
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# CGAL (header-only here: kd-trees and point sets, no GMP/MPFR symbols end up in the library) is
# a build-time dependency only, so the installed package asks its consumers for TBB alone.
target_link_libraries(dms PRIVATE TBB::tbb $<BUILD_INTERFACE:CGAL::CGAL> $<BUILD_INTERFACE:dms_warnings>)
# CGAL's kernels want strict IEEE rounding; keep -ffast-math out of this target.
set_target_properties(dms PROPERTIES EXPORT_NAME dms OUTPUT_NAME dms
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# Header-only JSON reader of the profile files (profile_io.cpp); BUILD_INTERFACE: nothing to link
# for consumers of the installed static library.
target_link_libraries(dms PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
