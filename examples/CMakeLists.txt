# Example hosts: other renderers' view of libdms (public headers and dms::dms only).
add_executable(minimal_host minimal_host.cpp)
target_link_libraries(minimal_host PRIVATE dms::dms dms_warnings)
if(DMS_BUILD_TESTS)
  add_test(NAME example_minimal_host COMMAND minimal_host)
  set_tests_properties(example_minimal_host PROPERTIES LABELS core TIMEOUT 120)
endif()
