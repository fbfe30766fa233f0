# One GoogleTest executable per area, registered with CTest.
# Labels: "core" (fast, default), "host", "app", "heavy" (big scenes: excluded from the default
# suite, run with `ctest -L heavy`), "install".
find_package(GTest CONFIG REQUIRED)

set(DMS_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
# Public data (Stanford meshes, env maps) lives outside the repo; tests that use it skip cleanly
# when it is absent.
set(DMS_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Optional public test data")

# dms_add_test(NAME SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
function(dms_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main dms_warnings)
  target_compile_definitions(${name} PRIVATE
    DMS_TEST_DATA_DIR="${DMS_TEST_DATA_DIR}" DMS_SHARED_DATA_DIR="${DMS_SHARED_DATA_DIR}"
    DMS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  if(NOT T_LABELS)
    set(T_LABELS core)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

dms_add_test(test_geometry SOURCES test_geometry.cpp LIBS dms::dms)

# ---- per-area suites (each area adds its line here) ----
file(GLOB _dms_test_areas CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
foreach(area ${_dms_test_areas})
  include(${area})
endforeach()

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

# ---- the source tree embedded with add_subdirectory needs only the library's dependencies ----
# Configure only (a few seconds): the host's, the apps' and the tests' packages are disabled, so
# the configuration fails if any optional part is still on for a subproject.
add_test(NAME subproject_configure
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/subproject
    -B ${CMAKE_CURRENT_BINARY_DIR}/subproject_work -G ${CMAKE_GENERATOR}
    -DDMS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DCMAKE_DISABLE_FIND_PACKAGE_embree=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenEXR=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON)
set_tests_properties(subproject_configure PROPERTIES LABELS "install" TIMEOUT 120)
