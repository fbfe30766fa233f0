# Installs libdms (library, public headers, CMake package dms::dms). Only libdms is exported: it is
# what other renderers link. The host (pbrt_integration) and the apps install as programs.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(DMS_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/dms")

install(TARGETS dms EXPORT dmsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY libdms/include/dms DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${PROJECT_BINARY_DIR}/libdms/include/dms/version.h"
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dms)
install(EXPORT dmsTargets NAMESPACE dms:: DESTINATION ${DMS_INSTALL_CMAKEDIR})

configure_package_config_file(cmake/dmsConfig.cmake.in
  "${PROJECT_BINARY_DIR}/dmsConfig.cmake" INSTALL_DESTINATION ${DMS_INSTALL_CMAKEDIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/dmsConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/dmsConfig.cmake" "${PROJECT_BINARY_DIR}/dmsConfigVersion.cmake"
        DESTINATION ${DMS_INSTALL_CMAKEDIR})

foreach(app dms_render dms_fit)
  if(TARGET ${app})
    install(TARGETS ${app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
