cmake_minimum_required(VERSION 3.22)
project(dms VERSION 0.1.0
        DESCRIPTION "Dual-Matrix Sampling for translucent materials (diffusion BSSRDFs)"
        LANGUAGES CXX)

# ---- options (all prefixed DMS_) -------------------------------------------------------------
# Built as a subproject (add_subdirectory / FetchContent) only the library is built by default:
# a renderer that embeds libdms needs TBB, CGAL and nlohmann_json at build time and nothing else.
option(DMS_BUILD_HOST     "Build pbrt_integration (Embree/OpenEXR host) and dms_render" ${PROJECT_IS_TOP_LEVEL})
option(DMS_BUILD_APPS     "Build the command-line apps (dms_render, dms_fit)" ${PROJECT_IS_TOP_LEVEL})
option(DMS_BUILD_TESTS    "Build the GoogleTest suites and register them with CTest" ${PROJECT_IS_TOP_LEVEL})
option(DMS_BUILD_BENCHMARKS "Build the benchmark programs under bench/" ${PROJECT_IS_TOP_LEVEL})
option(DMS_BUILD_EXAMPLES "Build the example hosts under examples/" ${PROJECT_IS_TOP_LEVEL})
option(DMS_INSTALL        "Generate the install rules (library, headers, CMake package, data)" ${PROJECT_IS_TOP_LEVEL})
option(DMS_BUILD_FUZZERS  "Build libFuzzer targets (needs clang)" OFF)
option(DMS_SANITIZE       "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DMS_WERROR         "Treat warnings in our code as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(DmsWarnings)
include(DmsSanitizers)
include(DmsSourceLists)

# ---- dependencies: each one belongs to the module that needs it ------------------------------
find_package(TBB CONFIG REQUIRED)
find_package(CGAL CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
if(DMS_BUILD_HOST)
  find_package(embree 3 CONFIG REQUIRED)
  find_package(OpenEXR 3 CONFIG REQUIRED)
  find_package(PNG REQUIRED)
  find_package(ZLIB REQUIRED)
endif()
if(DMS_BUILD_APPS)
  find_package(Ceres 2.1 CONFIG REQUIRED)
endif()
if(DMS_BUILD_APPS OR DMS_BUILD_BENCHMARKS)
  find_package(CLI11 2 CONFIG REQUIRED)  # the apps' and the bench programs' command lines
endif()

if(DMS_BUILD_TESTS)
  enable_testing()
endif()
# Public data (Stanford meshes, environment maps, pbrt-v4 scenes) lives outside the repository.
# Tests and benchmarks that use it skip with a message when this is empty or lacks their file.
set(DMS_SHARED_DATA_DIR "$ENV{DMS_SHARED_DATA_DIR}" CACHE PATH
    "Directory of the optional public test data (default: the environment variable; empty: skip)")

add_subdirectory(libdms)
if(DMS_BUILD_HOST)
  add_subdirectory(pbrt_integration)
endif()
if(DMS_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(DMS_BUILD_TESTS OR DMS_BUILD_BENCHMARKS)
  add_subdirectory(support)
endif()
if(DMS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(DMS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(DMS_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DMS_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(DMS_INSTALL)
  include(DmsInstall)
endif()
