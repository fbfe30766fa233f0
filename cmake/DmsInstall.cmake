# Installs libdms (libraries, public headers, CMake package with dms::dms and dms::diffusion).
# Only libdms is exported: it is what other renderers link. The host (pbrt_integration) and the apps install as programs.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(DMS_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/dms")

install(TARGETS dms dms_diffusion EXPORT dmsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY libdms/include/dms DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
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

# Data the programs find relative to their own location (<prefix>/bin/../share/dms): the bundled
# default scene of dms_render, the fitted profiles of the measured media, and dms_fit's plot script.
set(DMS_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/dms")
install(FILES data/scenes/default.pbrt DESTINATION ${DMS_INSTALL_DATADIR}/scenes)
install(DIRECTORY data/profiles DESTINATION ${DMS_INSTALL_DATADIR})
install(FILES scripts/plot_profile.py DESTINATION ${DMS_INSTALL_DATADIR}/scripts)

# pkg-config for build systems other than CMake: `pkg-config --static --cflags --libs dms`.
# Relocatable: the prefix is found from the .pc file's own place, so `--prefix` at install works.
file(RELATIVE_PATH DMS_PC_TO_PREFIX "/root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/root")
configure_file(cmake/dms.pc.in "${PROJECT_BINARY_DIR}/dms.pc" @ONLY)
configure_file(cmake/dms-diffusion.pc.in "${PROJECT_BINARY_DIR}/dms-diffusion.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/dms.pc" "${PROJECT_BINARY_DIR}/dms-diffusion.pc"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
