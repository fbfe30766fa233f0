# libdms: Integrator "dms" for pbrt-v4 (added to pbrt-v4's tree by libdms's
# scripts/build-pbrt-v4.sh and included from pbrt-v4's CMakeLists.txt).
#
# libdms comes from find_package(dms) (its installed CMake package; set dms_DIR or
# CMAKE_PREFIX_PATH). libdms's headers need C++20 and pbrt-v4 is C++17, so the one file
# that includes them, dms_bridge.cpp, is its own C++20 library; dms.cpp (the integrator)
# is compiled into pbrt_lib with pbrt-v4's own flags. Nothing here changes how pbrt-v4's
# other files are compiled.

find_package (dms 0.1 CONFIG REQUIRED)
message (STATUS "libdms for Integrator \"dms\": ${dms_DIR} (version ${dms_VERSION})")

add_library (pbrt_dms_bridge STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/pbrt/cpu/dms_bridge.cpp)
set_target_properties (pbrt_dms_bridge PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
                       POSITION_INDEPENDENT_CODE ON)
target_include_directories (pbrt_dms_bridge PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries (pbrt_dms_bridge PRIVATE dms::dms)
set_property (TARGET pbrt_dms_bridge PROPERTY FOLDER "ext")

target_sources (pbrt_lib PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/pbrt/cpu/dms.cpp)
target_link_libraries (pbrt_lib PRIVATE pbrt_dms_bridge)
