# dms_warnings: an INTERFACE target carrying the project's warning flags. Our own targets link it
# PRIVATE-ly, so the flags never leak into consumers of the installed package.
add_library(dms_warnings INTERFACE)
target_compile_options(dms_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-missing-field-initializers>
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>
  $<$<AND:$<BOOL:${DMS_WERROR}>,$<CXX_COMPILER_ID:GNU,Clang>>:-Werror>)
