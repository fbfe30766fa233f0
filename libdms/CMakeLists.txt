# libdms: the renderer-agnostic core. Knows nothing about Embree, OpenEXR or scene files; its
# public headers (include/dms/) expose only the standard library.
configure_file(include/dms/version.h.in "${CMAKE_CURRENT_BINARY_DIR}/include/dms/version.h" @ONLY)

# Two libraries, each with an explicit list of its files:
#  - dms_diffusion (dms::diffusion): diffusion profiles, Fresnel moments, measured media and
#    profile files. Standard library only (nlohmann_json at build time): what a renderer that
#    wants just the BSSRDF takes.
#  - dms (dms::dms): the sampling, the light clusters and the four methods; needs TBB (and CGAL
#    at build time). Links dms::diffusion publicly.
# Paths are relative to include/dms/ (headers) and src/ (sources). The folders are the
# architecture (docs/design.md): include/dms/*.h is the front door a host includes (dms.h and what
# it includes); diffusion/ is the dms::diffusion component; sampling/, lights/ and methods/ are the
# building blocks (research API); src/util/ holds what several of them share.
set(DMS_DIFFUSION_HEADERS
  geometry.h spectrum.h
  diffusion/fresnel.h diffusion/media.h diffusion/profile.h diffusion/profile_io.h)
set(DMS_DIFFUSION_SOURCES
  diffusion/fresnel.cpp diffusion/media.cpp diffusion/profile.cpp diffusion/profile_fitted.cpp
  diffusion/profile_access.h diffusion/profile_fitted.h diffusion/profile_footprint.cpp
  diffusion/profile_footprint.h diffusion/profile_io.cpp)
set(DMS_HEADERS
  arbree.h dms.h dual_matrix.h jensen_buhler.h light_samples.h multiple_scattering.h reference.h
  scene_input.h
  sampling/camera_clusters.h sampling/sample_hierarchy.h sampling/surface_samples.h
  lights/irradiance.h lights/light_clusters.h lights/light_tree.h lights/row_column_sampling.h
  methods/gather_kernel.h methods/ls_pass.h methods/sc_pass.h methods/single_scattering.h
  util/random.h util/timer.h)
set(DMS_SOURCES
  dms.cpp multiple_scattering.cpp version.cpp
  sampling/camera_clusters.cpp sampling/sample_hierarchy.cpp sampling/surface_samples.cpp
  sampling/voronoi_areas.cpp sampling/voronoi_areas.h
  lights/column_clustering.cpp lights/irradiance.cpp lights/light_clustering_internal.h
  lights/light_clusters.cpp lights/light_evaluation.cpp lights/light_tree.cpp
  lights/lightslice.cpp lights/row_column_sampling.cpp
  methods/arbree.cpp methods/dual_matrix.cpp methods/gather_traversal.h methods/jensen_buhler.cpp
  methods/kernel_scene.cpp methods/ls_pass.cpp methods/rd_bound_table.h methods/reference.cpp
  methods/render_common_internal.h methods/sc_pass.cpp methods/single_scattering.cpp
  methods/single_scattering_internal.h
  util/progress_internal.h util/shadow_ray_batch.h)

list(TRANSFORM DMS_DIFFUSION_HEADERS PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/include/dms/")
list(TRANSFORM DMS_DIFFUSION_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/")
list(TRANSFORM DMS_HEADERS PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/include/dms/")
list(TRANSFORM DMS_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/")
# A file under src/ or include/dms/ that no list names fails the configuration (it would silently
# not be built or installed).
dms_require_listed(DIR "${CMAKE_CURRENT_SOURCE_DIR}" GLOBS src/*.cpp src/*.h include/dms/*.h
  FILES ${DMS_DIFFUSION_HEADERS} ${DMS_DIFFUSION_SOURCES} ${DMS_HEADERS} ${DMS_SOURCES})

add_library(dms_diffusion ${DMS_DIFFUSION_SOURCES} ${DMS_DIFFUSION_HEADERS})
add_library(dms::diffusion ALIAS dms_diffusion)
target_compile_features(dms_diffusion PUBLIC cxx_std_20)
target_include_directories(dms_diffusion
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Header-only JSON reader of the profile files (profile_io.cpp); BUILD_INTERFACE: nothing to link
# for consumers of the installed static library.
target_link_libraries(dms_diffusion PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                                            $<BUILD_INTERFACE:dms_warnings>)
set_target_properties(dms_diffusion PROPERTIES EXPORT_NAME diffusion OUTPUT_NAME dms_diffusion
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

add_library(dms ${DMS_SOURCES} ${DMS_HEADERS})
add_library(dms::dms ALIAS dms)
target_compile_features(dms PUBLIC cxx_std_20)
target_include_directories(dms
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dms PUBLIC dms_diffusion)
# CGAL (header-only here: kd-trees and point sets, no GMP/MPFR symbols end up in the library) is
# a build-time dependency only, so the installed package asks its consumers for TBB alone.
target_link_libraries(dms PRIVATE TBB::tbb $<BUILD_INTERFACE:CGAL::CGAL> $<BUILD_INTERFACE:dms_warnings>)
# CGAL's kernels want strict IEEE rounding; keep -ffast-math out of this target.
set_target_properties(dms PROPERTIES EXPORT_NAME dms OUTPUT_NAME dms
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

# White-box tests only (never installed or exported): the internal header-only accessors under
# src/ (diffusion/profile_access.h: a dipole profile's constants).
add_library(dms_internal INTERFACE)
target_include_directories(dms_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dms_internal INTERFACE dms_diffusion)

# Export headers for shared builds (BUILD_SHARED_LIBS=ON): dms/export.h (DMS_EXPORT) and
# dms/diffusion/export.h (DMS_DIFFUSION_EXPORT), generated and installed with the headers. Static
# builds define DMS_STATIC_DEFINE / DMS_DIFFUSION_STATIC_DEFINE for themselves and their
# consumers (the CMake package and the pkg-config files carry them). A shared build hides every
# symbol (-fvisibility=hidden, inline functions too) except what the installed headers mark:
# each non-inline function, and each class with out-of-line or virtual members, carries
# DMS_EXPORT (dms::dms) or DMS_DIFFUSION_EXPORT (dms::diffusion, whose headers are geometry.h,
# spectrum.h and diffusion/). Internal code under src/ is not reachable from outside.
include(GenerateExportHeader)
generate_export_header(dms BASE_NAME DMS
  EXPORT_FILE_NAME "${CMAKE_CURRENT_BINARY_DIR}/include/dms/export.h")
generate_export_header(dms_diffusion BASE_NAME DMS_DIFFUSION
  EXPORT_FILE_NAME "${CMAKE_CURRENT_BINARY_DIR}/include/dms/diffusion/export.h")
target_include_directories(dms_diffusion PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
# Installed shared libdms finds libdms_diffusion beside itself.
set_target_properties(dms PROPERTIES INSTALL_RPATH "$ORIGIN")
if(BUILD_SHARED_LIBS)
  set_target_properties(dms dms_diffusion PROPERTIES
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
else()
  target_compile_definitions(dms PUBLIC DMS_STATIC_DEFINE)
  target_compile_definitions(dms_diffusion PUBLIC DMS_DIFFUSION_STATIC_DEFINE)
  set(DMS_PC_CFLAGS "-DDMS_STATIC_DEFINE" PARENT_SCOPE)
  set(DMS_DIFFUSION_PC_CFLAGS "-DDMS_DIFFUSION_STATIC_DEFINE" PARENT_SCOPE)
endif()
