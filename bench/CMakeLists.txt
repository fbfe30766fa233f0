# Benchmarks: programs that print timings and write CSV (never timed unit tests).
add_executable(bench_surface_samples bench_surface_samples.cpp)
target_link_libraries(bench_surface_samples PRIVATE dms::support dms::dms TBB::tbb dms_warnings)
target_compile_definitions(bench_surface_samples PRIVATE DMS_SHARED_DATA_DIR="${DMS_SHARED_DATA_DIR}")
if(TARGET dms_pbrt)  # --bunny / --mesh read PLY through the host
  target_link_libraries(bench_surface_samples PRIVATE dms::pbrt)
  target_compile_definitions(bench_surface_samples PRIVATE DMS_BENCH_HAVE_PLY)
endif()

# Light clustering (LightSlice, MRCS) at DMS scale; reuses the test scene header.
add_executable(bench_light_clusters bench_light_clusters.cpp)
target_link_libraries(bench_light_clusters PRIVATE dms::support dms::dms dms_warnings)

# Diffusion profile evaluation cost (float fast path, double path, upper bound), ns/evaluation.
add_executable(bench_profiles bench_profiles.cpp)
target_link_libraries(bench_profiles PRIVATE dms::dms dms_warnings)

# Dual-Matrix Sampling vs the reference vs Jensen-Buhler on a close-up scene (issue 6).
add_executable(bench_dms bench_dms.cpp)
target_link_libraries(bench_dms PRIVATE dms::support dms::dms dms_warnings)

# Embree host throughput (occlusion / closest hit, packet widths 1-16), Mrays/s.
if(TARGET dms_pbrt)
  add_executable(bench_embree bench_embree.cpp)
  target_link_libraries(bench_embree PRIVATE dms::pbrt dms::dms TBB::tbb dms_warnings)
  target_compile_definitions(bench_embree PRIVATE DMS_SHARED_DATA_DIR="${DMS_SHARED_DATA_DIR}")
endif()

# Scene parser / PLY reader speed (parser helper, issue 4).
if(TARGET dms_pbrt)
  add_executable(bench_parser bench_parser.cpp)
  target_link_libraries(bench_parser PRIVATE dms::pbrt dms::dms dms_warnings)
  target_compile_definitions(bench_parser PRIVATE
    DMS_SHARED_DATA_DIR="${DMS_SHARED_DATA_DIR}")
endif()

# The version of the code the exact reference depends on, for bench_arbree_scene's reference
# cache (bench_closeup keys its cache by its own executable's contents): a hash of every library
# and host source file except the other methods' own implementation files (which the reference
# never calls). Regenerated at build time whenever one of those files changes (the list is
# refreshed when files are added).
file(GLOB_RECURSE DMS_REFERENCE_CODE CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/libdms/src/* ${PROJECT_SOURCE_DIR}/libdms/include/*
  ${PROJECT_SOURCE_DIR}/pbrt_integration/src/* ${PROJECT_SOURCE_DIR}/pbrt_integration/include/*
  ${PROJECT_SOURCE_DIR}/data/profiles/*)
list(FILTER DMS_REFERENCE_CODE EXCLUDE REGEX
  "/(arbree|dual_matrix|jensen_buhler|ls_pass|sc_pass|camera_clusters|gather_traversal)\\.(cpp|h)$")
list(SORT DMS_REFERENCE_CODE)
string(REPLACE ";" "\n" _dms_ref_list "${DMS_REFERENCE_CODE}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/reference_code_files.txt
  CONTENT "${_dms_ref_list}\n")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/reference_code_hash.h
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -DLIST=${CMAKE_CURRENT_BINARY_DIR}/generated/reference_code_files.txt
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/reference_code_hash.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/reference_code_hash.cmake
  DEPENDS ${DMS_REFERENCE_CODE} ${CMAKE_CURRENT_SOURCE_DIR}/reference_code_hash.cmake
          ${CMAKE_CURRENT_BINARY_DIR}/generated/reference_code_files.txt
  COMMENT "Hashing the reference's code (bench reference caches)" VERBATIM)
add_custom_target(dms_reference_code_hash DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/generated/reference_code_hash.h)

# The close-up "Sculpture" situation through the whole host: every method vs the reference.
if(TARGET dms_pbrt)
  add_executable(bench_closeup bench_closeup.cpp)
  target_link_libraries(bench_closeup PRIVATE dms::pbrt dms::dms nlohmann_json::nlohmann_json dms_warnings)
  # The bunny variant reads the public data (DMS_SHARED_DATA_DIR; skipped when empty).
  target_compile_definitions(bench_closeup PRIVATE DMS_SHARED_DATA_DIR="${DMS_SHARED_DATA_DIR}")
endif()

# Fitted compact profiles (dms_fit, issue 7) vs the better dipole: ns per RGB evaluation.
add_executable(bench_fitted_profile bench_fitted_profile.cpp)
target_link_libraries(bench_fitted_profile PRIVATE dms::dms dms_warnings)
target_compile_definitions(bench_fitted_profile PRIVATE DMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# RMSE / mean between two images (for equal-quality comparisons from the command line).
if(TARGET dms_pbrt)
  add_executable(image_diff image_diff.cpp)
  target_link_libraries(image_diff PRIVATE dms::pbrt dms_warnings)
  add_executable(image_regions image_regions.cpp)
  target_link_libraries(image_regions PRIVATE dms::pbrt dms_warnings)
endif()

# Arbree et al. 2008 subsurface lightcuts vs the reference: time, error, cut size, cache hit rate.
add_executable(bench_arbree bench_arbree.cpp)
target_link_libraries(bench_arbree PRIVATE dms::support dms::dms dms_warnings)

# The whole image (issue 15): time split translucent vs non-translucent, diffuse shadow rays per
# pixel sample, per-sample vs interleaved MRCS, their error against every VPL at every sample.
if(TARGET dms_pbrt)
  add_executable(bench_whole_image bench_whole_image.cpp)
  target_link_libraries(bench_whole_image PRIVATE dms::pbrt dms::dms dms_warnings)
  target_compile_definitions(bench_whole_image PRIVATE DMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The Arbree et al. baseline on a scene file through the host vs the reference, dms and jb (issue 12).
if(TARGET dms_pbrt)
  add_executable(bench_arbree_scene bench_arbree_scene.cpp)
  target_link_libraries(bench_arbree_scene PRIVATE dms::pbrt dms::dms dms_warnings)
  target_include_directories(bench_arbree_scene PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  add_dependencies(bench_arbree_scene dms_reference_code_hash)
endif()

# Reconstruction grain of the flat slab through the host (issue 13): centre mean and pixel
# std/mean per method and sample spacing, sample-generation and libdms time.
if(TARGET dms_pbrt)
  add_executable(bench_grain bench_grain.cpp)
  target_link_libraries(bench_grain PRIVATE dms::pbrt dms::dms nlohmann_json::nlohmann_json dms_warnings)
  target_compile_definitions(bench_grain PRIVATE DMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Heap memory of pass 1 per stage vs the sample set's size (issue 11's memory target), 1M samples.
add_executable(bench_pass1_memory bench_pass1_memory.cpp)
target_link_libraries(bench_pass1_memory PRIVATE dms::support dms::dms dms_warnings)

# One command-line convention for every bench program (support/bench_cli.h: CLI11, --name=value,
# --csv, --threads): each links the support library and CLI11.
get_property(_dms_bench_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
foreach(t ${_dms_bench_targets})
  if(t MATCHES "^bench_")
    target_link_libraries(${t} PRIVATE dms::support CLI11::CLI11)
  endif()
endforeach()
