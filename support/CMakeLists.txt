# The support library of the tests and the benchmarks (header-only): synthetic scenes
# (dms_test_scene.h, lights_test_scene.h, samples_test_meshes.h), checks of surface samples
# (sample_checks.h), error metrics (metrics.h), running a built program (run_program.h) and, with
# the host, rendering a scene file through the dms_render flow (render_job.h). Benchmarks link it instead of reaching into tests/.
add_library(dms_support INTERFACE)
add_library(dms::support ALIAS dms_support)
target_include_directories(dms_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# CGAL (header-only) for the sample checks of sample_checks.h; libdms uses it at build time only.
target_link_libraries(dms_support INTERFACE dms::dms CGAL::CGAL)

if(TARGET dms_pbrt)
  add_library(dms_support_host INTERFACE)
  add_library(dms::support_host ALIAS dms_support_host)
  target_link_libraries(dms_support_host INTERFACE dms_support dms::pbrt)
endif()
