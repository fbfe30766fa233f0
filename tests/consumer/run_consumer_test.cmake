# Installs the build tree into a scratch prefix, then, against that prefix only:
#  - configures, builds and runs the consumer project (consumer + examples/minimal_host.cpp, which
#    renders through dms::Render) with find_package(dms CONFIG REQUIRED), CGAL and nlohmann_json
#    made unfindable;
#  - builds and runs tests/consumer_diffusion (dms::diffusion alone) with TBB made unfindable;
#  - compiles both consumers again with pkg-config's flags (dms, dms-diffusion), if installed;
#  - checks that the installed programs find their data under <prefix>/share/dms.
set(prefix "${DMS_WORK_DIR}/prefix")
file(REMOVE_RECURSE "${DMS_WORK_DIR}")
include("${CMAKE_CURRENT_LIST_DIR}/../run_checked.cmake")
run(${CMAKE_COMMAND} --install "${DMS_BUILD_DIR}" --prefix "${prefix}")
# CGAL and nlohmann_json made unfindable: the package must need TBB alone.
run(${CMAKE_COMMAND} -S "${DMS_CONSUMER_SRC}" -B "${DMS_WORK_DIR}/build" -G "${DMS_GENERATOR}"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release -DDMS_EXAMPLE_SRC=${DMS_EXAMPLE_SRC}
    -DCMAKE_DISABLE_FIND_PACKAGE_CGAL=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)
run(${CMAKE_COMMAND} --build "${DMS_WORK_DIR}/build")
run("${DMS_WORK_DIR}/build/consumer")
run("${DMS_WORK_DIR}/build/minimal_host")
# The diffusion part alone, with TBB made unfindable: dms::diffusion must need nothing else.
run(${CMAKE_COMMAND} -S "${DMS_CONSUMER_SRC}/../consumer_diffusion" -B "${DMS_WORK_DIR}/build-diffusion"
    -G "${DMS_GENERATOR}" -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON)
run(${CMAKE_COMMAND} --build "${DMS_WORK_DIR}/build-diffusion")
run("${DMS_WORK_DIR}/build-diffusion/consumer_diffusion")

foreach(f scenes/default.pbrt profiles/marble.json scripts/plot_profile.py)
  if(NOT EXISTS "${prefix}/share/dms/${f}")
    message(FATAL_ERROR "not installed: share/dms/${f}")
  endif()
endforeach()

# The installed package must not ask its consumers for build-time-only dependencies.
file(GLOB_RECURSE configs "${prefix}/lib*/cmake/dms/*.cmake")
foreach(c ${configs})
  file(READ "${c}" text)
  if(text MATCHES "find_dependency\\((CGAL|nlohmann)|CGAL::|nlohmann_json::")
    message(FATAL_ERROR "${c} names a build-time-only dependency (CGAL or nlohmann_json)")
  endif()
endforeach()

find_program(PKG_CONFIG pkg-config)
if(PKG_CONFIG)
  file(GLOB pc "${prefix}/lib*/pkgconfig/dms.pc")
  get_filename_component(pcdir "${pc}" DIRECTORY)
  set(ENV{PKG_CONFIG_PATH} "${pcdir}")
  # pkg-config gives no run path: a shared build's programs find the libraries through this.
  get_filename_component(libdir "${pcdir}" DIRECTORY)
  set(ENV{LD_LIBRARY_PATH} "${libdir}:$ENV{LD_LIBRARY_PATH}")
  execute_process(COMMAND ${PKG_CONFIG} --static --cflags --libs dms
                  OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pkg-config --libs dms failed")
  endif()
  separate_arguments(flags UNIX_COMMAND "${flags}")
  run(c++ -std=c++20 "${DMS_CONSUMER_SRC}/main.cpp" -o "${DMS_WORK_DIR}/consumer_pc" ${flags})
  run("${DMS_WORK_DIR}/consumer_pc")
  execute_process(COMMAND ${PKG_CONFIG} --static --cflags --libs dms-diffusion
                  OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR flags MATCHES "tbb")
    message(FATAL_ERROR "pkg-config dms-diffusion failed or names TBB: ${flags}")
  endif()
  separate_arguments(flags UNIX_COMMAND "${flags}")
  run(c++ -std=c++20 "${DMS_CONSUMER_SRC}/../consumer_diffusion/main.cpp"
      -o "${DMS_WORK_DIR}/consumer_diffusion_pc" ${flags})
  run("${DMS_WORK_DIR}/consumer_diffusion_pc")
else()
  message(STATUS "pkg-config not found: the dms.pc check is skipped")
endif()

# dms_render installed without its source tree next to it still finds the default scene.
if(EXISTS "${prefix}/bin/dms_render")
  execute_process(COMMAND "${prefix}/bin/dms_render" --version OUTPUT_VARIABLE version
                  RESULT_VARIABLE rc)
  file(REAL_PATH "${prefix}/share/dms/scenes/default.pbrt" want)
  string(FIND "${version}" "default scene: ${want}" at)
  if(NOT rc EQUAL 0 OR at EQUAL -1)
    message(FATAL_ERROR "installed dms_render does not use its installed default scene "
                        "${want}:\n${version}")
  endif()
endif()
