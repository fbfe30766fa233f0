# Thin command-line front ends: argument parsing and calls into the libraries.
if(TARGET dms_pbrt)
  add_executable(dms_render dms_render.cpp)
  target_link_libraries(dms_render PRIVATE dms::pbrt CLI11::CLI11 dms_warnings)
  target_compile_definitions(dms_render PRIVATE DMS_CERES_VERSION="${Ceres_VERSION}")
endif()

# dms_fit's subcommands and the fitting code (Ceres) under fit/, listed explicitly (tests/ compiles
# some of them into test_fit too); a file on disk that no list names fails the configuration.
set(DMS_FIT_SOURCES
  commands.h eval_command.cpp fit_args.cpp fit_args.h fit_command.cpp fitting.cpp fitting.h
  inversion.cpp inversion.h invert_command.cpp profile_fit_job.cpp profile_fit_job.h)
list(TRANSFORM DMS_FIT_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/fit/")
dms_require_listed(DIR "${CMAKE_CURRENT_SOURCE_DIR}" GLOBS *.cpp *.h
  FILES dms_render.cpp dms_fit.cpp ${DMS_FIT_SOURCES})
add_executable(dms_fit dms_fit.cpp ${DMS_FIT_SOURCES})
target_include_directories(dms_fit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fit)
target_link_libraries(dms_fit PRIVATE dms::dms Ceres::ceres nlohmann_json::nlohmann_json CLI11::CLI11
  dms_warnings)
target_compile_definitions(dms_fit PRIVATE
  DMS_CERES_VERSION="${Ceres_VERSION}" DMS_EMBREE_VERSION="${embree_VERSION}"
  DMS_OPENEXR_VERSION="${OpenEXR_VERSION}" DMS_SOURCE_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
