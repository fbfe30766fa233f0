# libdms: the renderer-agnostic core. Knows nothing about Embree, OpenEXR or scene files; its
# public headers (include/dms/) expose only the standard library.
configure_file(include/dms/version.h.in "${CMAKE_CURRENT_BINARY_DIR}/include/dms/version.h" @ONLY)

# Two libraries, each with an explicit list of its files:
#  - dms_diffusion (dms::diffusion): diffusion profiles, Fresnel moments, measured media and
#    profile files. Standard library only (nlohmann_json at build time): what a renderer that
#    wants just the BSSRDF takes.
#  - dms (dms::dms): the sampling, the light clusters and the four methods; needs TBB (and CGAL
#    at build time). Links dms::diffusion publicly.
set(DMS_DIFFUSION_HEADERS fresnel.h geometry.h media.h profile.h profile_io.h spectrum.h)
set(DMS_DIFFUSION_SOURCES
  fresnel.cpp media.cpp profile.cpp profile_fitted.cpp profile_fitted.h profile_footprint.cpp
  profile_footprint.h profile_io.cpp)
set(DMS_HEADERS
  arbree.h camera_clusters.h dms.h dual_matrix.h gather_kernel.h irradiance.h jensen_buhler.h
  light_clusters.h light_samples.h light_tree.h ls_pass.h multiple_scattering.h reference.h
  row_column_sampling.h sample_hierarchy.h sc_pass.h scene_input.h single_scattering.h
  surface_samples.h)
set(DMS_SOURCES
  arbree.cpp camera_clusters.cpp column_clustering.cpp dms.cpp dual_matrix.cpp irradiance.cpp
  jensen_buhler.cpp kernel_scene.cpp light_clusters.cpp light_evaluation.cpp light_tree.cpp
  lightslice.cpp ls_pass.cpp multiple_scattering.cpp reference.cpp row_column_sampling.cpp
  sample_hierarchy.cpp sc_pass.cpp single_scattering.cpp surface_samples.cpp version.cpp
  voronoi_areas.cpp
  gather_traversal.h light_clustering_internal.h progress_internal.h rd_bound_table.h
  render_common_internal.h single_scattering_internal.h voronoi_areas.h)

# A file in src/ or include/dms/ that no list names would silently not be built or installed.
file(GLOB _dms_on_disk RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp" "${CMAKE_CURRENT_SOURCE_DIR}/src/*.h"
  "${CMAKE_CURRENT_SOURCE_DIR}/include/dms/*.h")
foreach(f ${_dms_on_disk})
  get_filename_component(_name "${f}" NAME)
  if(f MATCHES "^include/")
    set(_lists DMS_DIFFUSION_HEADERS DMS_HEADERS)
  else()
    set(_lists DMS_DIFFUSION_SOURCES DMS_SOURCES)
  endif()
  set(_listed FALSE)
  foreach(l ${_lists})
    if(_name IN_LIST ${l})
      set(_listed TRUE)
    endif()
  endforeach()
  if(NOT _listed)
    message(FATAL_ERROR "libdms/${f} is in no file list: add it to one of ${_lists} in "
                        "libdms/CMakeLists.txt")
  endif()
endforeach()
list(TRANSFORM DMS_DIFFUSION_HEADERS PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/include/dms/")
list(TRANSFORM DMS_DIFFUSION_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/")
list(TRANSFORM DMS_HEADERS PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/include/dms/")
list(TRANSFORM DMS_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/")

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
