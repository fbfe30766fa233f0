# dms_pbrt: the pbrt-v4-like host that libdms plugs into: scene parser, Embree geometry and
# visibility, cameras, lights, VPLs, film and image I/O, and the integrator adapter.
file(GLOB DMS_PBRT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
file(GLOB DMS_PBRT_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/include/dms_pbrt/*.h")

add_library(dms_pbrt STATIC ${DMS_PBRT_SOURCES} ${DMS_PBRT_HEADERS})
add_library(dms::pbrt ALIAS dms_pbrt)
target_compile_features(dms_pbrt PUBLIC cxx_std_20)
target_include_directories(dms_pbrt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dms_pbrt
  PUBLIC  dms::dms
  PRIVATE embree OpenEXR::OpenEXR PNG::PNG ZLIB::ZLIB TBB::tbb nlohmann_json::nlohmann_json dms_warnings)
target_compile_definitions(dms_pbrt PRIVATE
  DMS_EMBREE_VERSION="${embree_VERSION}" DMS_OPENEXR_VERSION="${OpenEXR_VERSION}"
  DMS_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
