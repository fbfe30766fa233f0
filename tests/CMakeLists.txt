# One GoogleTest executable per area, registered with CTest, all in the one list below (a test
# whose file is missing or renamed fails the configuration instead of disappearing).
# Labels (tests/README.md): "core" libdms, "host" pbrt_integration, "app" the apps and their
# code (dms_render, dms_fit), "bench" the benchmark harness, "install" the package from outside,
# "heavy" long runs outside the default suite (`ctest -L heavy`).
find_package(GTest CONFIG REQUIRED)

set(DMS_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
# DMS_SHARED_DATA_DIR (top-level CMakeLists.txt): the public data; tests on it skip when empty.

# dms_add_test(NAME SOURCES ... [LIBS ...] LABELS ... [TIMEOUT s])
# Every test links the support library (support/: scenes, metrics, running programs); tests of
# the host also get its host part.
function(dms_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_LABELS)
    message(FATAL_ERROR "dms_add_test(${name}): LABELS is required")
  endif()
  add_executable(${name} ${T_SOURCES})
  set(_support dms::support)
  if("dms::pbrt" IN_LIST T_LIBS)
    list(APPEND _support dms::support_host)
  endif()
  target_link_libraries(${name} PRIVATE ${T_LIBS} ${_support} GTest::gtest GTest::gtest_main
                                        dms_warnings)
  target_compile_definitions(${name} PRIVATE
    DMS_TEST_DATA_DIR="${DMS_TEST_DATA_DIR}" DMS_SHARED_DATA_DIR="${DMS_SHARED_DATA_DIR}"
    DMS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

# ---- core: libdms ------------------------------------------------------------------------------
# Geometry, diffusion profiles, Fresnel moments, measured media, the oriented kernel.
dms_add_test(test_geometry SOURCES test_geometry.cpp LIBS dms::dms LABELS core)
dms_add_test(test_fresnel SOURCES test_fresnel.cpp LIBS dms::dms LABELS core)
dms_add_test(test_profiles SOURCES test_profiles.cpp LIBS dms::dms dms_internal LABELS core)
dms_add_test(test_media SOURCES test_media.cpp LIBS dms::dms LABELS core)
dms_add_test(test_kernel_geometry SOURCES test_kernel_geometry.cpp LIBS dms::dms dms_internal
             LABELS core)
dms_add_test(test_second_order SOURCES test_second_order.cpp LIBS dms::dms dms_internal LABELS core)
# Surface samples, sample hierarchy, exact reference; smooth reconstruction (footprint kernel,
# Voronoi areas, slab grain).
dms_add_test(test_surface_samples SOURCES test_surface_samples.cpp LIBS dms::dms TBB::tbb LABELS core)
dms_add_test(test_surface_samples_exact SOURCES test_surface_samples_exact.cpp LIBS dms::dms TBB::tbb LABELS core)
dms_add_test(test_hierarchy SOURCES test_hierarchy.cpp LIBS dms::dms TBB::tbb LABELS core)
dms_add_test(test_reference SOURCES test_reference.cpp LIBS dms::dms LABELS core)
dms_add_test(test_footprint SOURCES test_footprint.cpp LIBS dms::dms dms_internal LABELS core)
dms_add_test(test_sample_areas SOURCES test_sample_areas.cpp LIBS dms::dms LABELS core)
dms_add_test(test_grain SOURCES test_grain.cpp LIBS dms::dms LABELS core)
# Light clustering: LightSlice / exact irradiance estimators, matrix row-column sampling (TBB
# for tbb::task_arena in the determinism tests).
dms_add_test(test_light_clusters SOURCES test_light_clusters.cpp LIBS dms::dms TBB::tbb LABELS core)
dms_add_test(test_row_column_sampling SOURCES test_row_column_sampling.cpp LIBS dms::dms TBB::tbb LABELS core)
# The methods: camera clusters, the two passes, the JB and Arbree baselines, the front door,
# single scattering, NaN/Inf guards.
dms_add_test(test_camera_clusters SOURCES test_camera_clusters.cpp LIBS dms::dms LABELS core)
dms_add_test(test_dual_matrix SOURCES test_dual_matrix.cpp LIBS dms::dms LABELS core)
dms_add_test(test_jensen_buhler SOURCES test_jensen_buhler.cpp LIBS dms::dms LABELS core)
dms_add_test(test_arbree SOURCES test_arbree.cpp LIBS dms::dms LABELS core)
dms_add_test(test_exit_factor SOURCES test_exit_factor.cpp LIBS dms::dms LABELS core)
dms_add_test(test_gather_cost SOURCES test_gather_cost.cpp LIBS dms::dms LABELS core)
dms_add_test(test_front_door SOURCES test_front_door.cpp LIBS dms::dms LABELS core)
dms_add_test(test_single_scattering SOURCES test_single_scattering.cpp LIBS dms::dms LABELS core)
dms_add_test(test_nonfinite SOURCES test_nonfinite.cpp LIBS dms::dms LABELS core TIMEOUT 120)

# ---- host: pbrt_integration ----------------------------------------------------------------------
if(TARGET dms_pbrt)
  # Scene format: tokenizer, ParameterDictionary, directives, PLY, shapes, spectra -> sRGB,
  # transforms, pbrt-v4 scenes, every tests/bad_input case; the fuzzers' kept inputs.
  dms_add_test(test_parser SOURCES test_parser.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_ply SOURCES test_ply.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_transform SOURCES test_transform.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_color SOURCES test_color.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_pbrtv4 SOURCES test_pbrtv4.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_fuzz_regressions SOURCES test_fuzz_regressions.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  # Geometry, lighting, rendering of closed-form scenes.
  dms_add_test(test_camera SOURCES test_camera.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_embree SOURCES test_embree.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_lights SOURCES test_lights.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_vpls SOURCES test_vpls.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_caustics SOURCES test_caustics.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_render SOURCES test_render.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  # Image I/O (decoded with libpng and OpenEXR themselves), environment maps, sampling warps.
  dms_add_test(test_images SOURCES test_images.cpp LIBS dms::pbrt PNG::PNG OpenEXR::OpenEXR
               LABELS host TIMEOUT 120)
  dms_add_test(test_envmap SOURCES test_envmap.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  dms_add_test(test_sampling SOURCES test_sampling.cpp LIBS dms::pbrt LABELS host TIMEOUT 120)
  # Instanced translucent objects, spatially varying media from a textured reflectance.
  dms_add_test(test_instanced_translucent SOURCES test_instanced_translucent.cpp LIBS dms::pbrt
               LABELS host)
  dms_add_test(test_spatial_media SOURCES test_spatial_media.cpp LIBS dms::pbrt LABELS host
               TIMEOUT 120)
endif()

# ---- app: dms_render and dms_fit -------------------------------------------------------------------
if(TARGET dms_render)
  # End to end: outputs, stats, determinism per method, bad input, command-line misuse.
  dms_add_test(test_dms_render SOURCES test_dms_render.cpp LIBS dms::pbrt LABELS app TIMEOUT 600)
  target_compile_definitions(test_dms_render PRIVATE DMS_RENDER_EXE="$<TARGET_FILE:dms_render>"
    DMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_dms_render dms_render)
  # The absolute slab check through dms_render (closed form of the diffusion model and
  # numbers produced by Mitsuba 3; docs/validation.md).
  dms_add_test(test_validation SOURCES test_validation.cpp LIBS dms::pbrt LABELS app TIMEOUT 600)
  target_compile_definitions(test_validation PRIVATE DMS_RENDER_EXE="$<TARGET_FILE:dms_render>"
    DMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_validation dms_render)
  # Heavy: dms_render against Mitsuba 3 on the validation scenes (needs scripts/mitsuba-venv.sh;
  # skipped with a message, return code 77, when the venv is absent).
  add_test(NAME validation_mitsuba
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/validate.sh --check --build ${PROJECT_BINARY_DIR}
            --out ${CMAKE_CURRENT_BINARY_DIR}/validation)
  set_tests_properties(validation_mitsuba PROPERTIES LABELS heavy TIMEOUT 7200
    SKIP_RETURN_CODE 77 ENVIRONMENT "DMS_SHARED_DATA_DIR=${DMS_SHARED_DATA_DIR}")
endif()
if(TARGET dms_fit)
  # `dms_fit eval`: its JSON against reference values.
  dms_add_test(test_dms_fit_eval SOURCES test_dms_fit_eval.cpp
               LIBS dms::dms nlohmann_json::nlohmann_json LABELS app)
  add_dependencies(test_dms_fit_eval dms_fit)
  target_compile_definitions(test_dms_fit_eval PRIVATE DMS_FIT_EXE="$<TARGET_FILE:dms_fit>")
  # `dms_fit fit` / `invert` and the profile files. The fitting code lives in apps/fit and needs
  # Ceres, so it is compiled into the test directly; Ceres never enters libdms. One executable,
  # two tests: test_fit the fitting code, test_fit_app the built binary.
  set(_fit_dir "${PROJECT_SOURCE_DIR}/apps/fit")
  dms_add_test(test_fit
    SOURCES test_fit.cpp ${_fit_dir}/fitting.cpp ${_fit_dir}/inversion.cpp
            ${_fit_dir}/profile_fit_job.cpp ${_fit_dir}/fit_args.cpp
    LIBS dms::dms Ceres::ceres nlohmann_json::nlohmann_json CLI11::CLI11 LABELS app TIMEOUT 120)
  target_include_directories(test_fit PRIVATE ${_fit_dir})
  target_compile_definitions(test_fit PRIVATE DMS_FIT_EXE="$<TARGET_FILE:dms_fit>")
  add_dependencies(test_fit dms_fit)
  set_tests_properties(test_fit PROPERTIES ENVIRONMENT "GTEST_FILTER=-App*")
  # Under the sanitizers the fits themselves run 12x slower than in Release (10 s there, past
  # the timeout here); the sanitizer suite keeps the binary's argument handling and inversion,
  # the Release suite runs every fit.
  if(DMS_SANITIZE)
    set(_app_filter "AppFit.BadArgumentsExitOne:AppInvert.*")
  else()
    set(_app_filter "App*")
  endif()
  add_test(NAME test_fit_app COMMAND test_fit --gtest_brief=1 --gtest_filter=${_app_filter})
  set_tests_properties(test_fit_app PROPERTIES LABELS app TIMEOUT 120)
endif()

# ---- bench: the harness of scripts/bench.sh ------------------------------------------------------
# The harness of scripts/bench.sh (issue 14), never the study itself: the benchmark scenes are the
# output of their generator, and the whole pipeline (reference, sweeps, tables, plots) runs on one
# tiny problem (bench.sh --smoke: a 32x24 film, ~1500 surface samples, no Mitsuba; ~10-60 s).
# Both need a Python 3 with numpy and matplotlib and are skipped (77) without one.
if(TARGET dms_render)
  find_program(DMS_BENCH_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  add_test(NAME bench_scenes_up_to_date
    COMMAND sh -c "\"$0\" -c 'import numpy' 2>/dev/null || { echo 'skipped: no numpy'; exit 77; }; exec \"$0\" \"$1\" --check"
            ${DMS_BENCH_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/bench_scenes.py)
  set_tests_properties(bench_scenes_up_to_date PROPERTIES LABELS bench TIMEOUT 120 SKIP_RETURN_CODE 77)
  add_test(NAME bench_smoke
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/bench.sh --smoke --build ${PROJECT_BINARY_DIR}
            --out ${CMAKE_CURRENT_BINARY_DIR}/bench_smoke/results
            --work ${CMAKE_CURRENT_BINARY_DIR}/bench_smoke)
  set_tests_properties(bench_smoke PROPERTIES LABELS bench TIMEOUT 300 SKIP_RETURN_CODE 77
    ENVIRONMENT "DMS_BENCH_PYTHON=${DMS_BENCH_PYTHON}")
endif()

# ---- heavy: pbrt-v4 with Integrator "dms" ---------------------------------------------------------
# Integrator "dms" inside pbrt-v4 (issue 17, pbrt_integration/pbrt-v4/README.md): builds pbrt-v4
# with scripts/build-pbrt-v4.sh from the tree in the environment variable PBRT_V4_SRC and compares
# it with dms_render. Heavy (it builds pbrt-v4); skipped with a message (return code 77) when
# PBRT_V4_SRC is not set.
if(TARGET dms_render)
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(Python3_Interpreter_FOUND)
    add_test(NAME pbrt_v4_integration
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pbrt_v4/pbrt_v4_test.py
              --dms-render $<TARGET_FILE:dms_render> --source-dir ${PROJECT_SOURCE_DIR}
              --work-dir ${CMAKE_CURRENT_BINARY_DIR}/pbrt_v4
              --shared-data "${DMS_SHARED_DATA_DIR}")
    set_tests_properties(pbrt_v4_integration PROPERTIES LABELS heavy TIMEOUT 7200
      SKIP_RETURN_CODE 77)
  endif()
endif()

# ---- the installed package links from an outside project ----
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DDMS_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DDMS_CONSUMER_SRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DDMS_EXAMPLE_SRC=${PROJECT_SOURCE_DIR}/examples/minimal_host.cpp
    -DDMS_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DDMS_GENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS "install" TIMEOUT 600)

# ---- the source tree embedded with add_subdirectory builds with only the library's dependencies ----
# Configures tests/subproject with the host's, the apps' and the tests' packages unfindable (and
# CGAL without GMP), builds libdms and two programs in it and runs them
# (tests/subproject/run_subproject_test.cmake says what is left: TBB, and CGAL and nlohmann_json
# as headers). The first run compiles libdms once (~2-5 min on 2 busy cores); the build
# directory is kept, so later runs are incremental.
# Not in the sanitizer suite (it tests the build, and its own build is an ordinary Release one).
if(NOT DMS_SANITIZE)
  add_test(NAME subproject_build
    COMMAND ${CMAKE_COMMAND}
      -DDMS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DDMS_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/subproject_work
      -DDMS_GENERATOR=${CMAKE_GENERATOR}
      -DDMS_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/subproject/run_subproject_test.cmake)
  set_tests_properties(subproject_build PROPERTIES LABELS "install" TIMEOUT 900)
endif()
