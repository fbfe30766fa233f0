# Embeds the source tree in tests/subproject with add_subdirectory, with every package but the
# library's build dependencies made unfindable, builds it and runs its two programs:
#   unfindable: embree, OpenEXR, PNG, ZLIB (host), Ceres, Eigen3, CLI11 (apps), GTest (tests);
#   CGAL_DISABLE_GMP: CGAL is used header-only, without GMP/MPFR.
# What is left is what "only TBB" means for a source build: TBB is the one library linked; CGAL
# (with the Boost headers it includes) and nlohmann_json are header-only build dependencies.
# The programs must not link anything else (checked with readelf where it exists).
# Arguments: DMS_SOURCE_DIR, DMS_WORK_DIR, DMS_GENERATOR, optional DMS_LAUNCHER (ccache).
include("${CMAKE_CURRENT_LIST_DIR}/../run_checked.cmake")
set(args -DDMS_SOURCE_DIR=${DMS_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release -DCGAL_DISABLE_GMP=ON)
foreach(p embree OpenEXR PNG ZLIB Ceres Eigen3 CLI11 GTest)
  list(APPEND args -DCMAKE_DISABLE_FIND_PACKAGE_${p}=ON)
endforeach()
if(DMS_LAUNCHER)
  list(APPEND args -DCMAKE_CXX_COMPILER_LAUNCHER=${DMS_LAUNCHER})
endif()
# The build directory is kept between runs, so the compiler cache hits from the second run on.
run(${CMAKE_COMMAND} -S "${DMS_SOURCE_DIR}/tests/subproject" -B "${DMS_WORK_DIR}"
    -G "${DMS_GENERATOR}" ${args})
run(${CMAKE_COMMAND} --build "${DMS_WORK_DIR}" --parallel 2)
run("${DMS_WORK_DIR}/consumer")
run("${DMS_WORK_DIR}/example_host")
find_program(READELF readelf)
if(READELF)
  foreach(exe consumer example_host)
    execute_process(COMMAND ${READELF} -d "${DMS_WORK_DIR}/${exe}" OUTPUT_VARIABLE dyn)
    string(REGEX MATCHALL "\\(NEEDED\\)[^\n]*" needed "${dyn}")
    foreach(n ${needed})
      string(REGEX REPLACE ".*\\[(.*)\\].*" "\\1" lib "${n}")
      if(NOT lib MATCHES "^lib(tbb|dms|dms_diffusion|stdc\\+\\+|m|gcc_s|c|pthread)\\.so")
        message(FATAL_ERROR "${exe} of the subproject build links ${lib}: the library must need "
                            "TBB alone")
      endif()
      message(STATUS "${exe}: NEEDED ${lib}")
    endforeach()
  endforeach()
endif()
