# `dms_fit fit` / `invert` and the profile files (issue 7). The fitting code lives in apps/fit and
# needs Ceres, so it is compiled into the test directly; Ceres never enters libdms.
if(TARGET dms_fit AND TARGET Ceres::ceres)
  set(_fit_dir "${PROJECT_SOURCE_DIR}/apps/fit")
  dms_add_test(test_fit
    SOURCES test_fit.cpp ${_fit_dir}/fitting.cpp ${_fit_dir}/inversion.cpp
            ${_fit_dir}/profile_fit_job.cpp ${_fit_dir}/fit_args.cpp
    LIBS dms::dms Ceres::ceres nlohmann_json::nlohmann_json CLI11::CLI11 LABELS core)
  target_include_directories(test_fit PRIVATE ${_fit_dir})
  target_compile_definitions(test_fit PRIVATE DMS_FIT_EXE="$<TARGET_FILE:dms_fit>")
  add_dependencies(test_fit dms_fit)
  # The same executable: "core" runs the library-level tests, "app" the ones driving the binary.
  set_tests_properties(test_fit PROPERTIES
    ENVIRONMENT "GTEST_FILTER=-App*" TIMEOUT 120)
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
