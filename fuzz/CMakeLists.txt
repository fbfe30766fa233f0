# libFuzzer targets for the inputs a user hands us: scene text, PLY files and images.
# Configure with clang: -DCMAKE_CXX_COMPILER=clang++ -DDMS_BUILD_FUZZERS=ON -DDMS_SANITIZE=ON
# (scripts/fuzz.sh does this and runs each target for a given time).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DMS_BUILD_FUZZERS needs clang (libFuzzer); set CMAKE_CXX_COMPILER=clang++")
endif()
if(NOT TARGET dms_pbrt)
  message(FATAL_ERROR "DMS_BUILD_FUZZERS needs DMS_BUILD_HOST=ON")
endif()

# Coverage instrumentation for the code under test (without it libFuzzer only sees the harness
# and mutates blindly); the fuzzer runtime itself links into the fuzz executables only.
foreach(lib dms dms_pbrt)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

foreach(target fuzz_scene_parser fuzz_ply fuzz_image)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE dms::pbrt dms_warnings)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
