# dms_pbrt: the pbrt-v4-like host that libdms plugs into: scene parser, Embree geometry and
# visibility, cameras, lights, VPLs, film and image I/O, and the integrator adapter.
# Explicit lists (relative to src/ and include/dms_pbrt/); a file on disk that neither names
# fails the configuration.
set(DMS_PBRT_SOURCES
  beam_diffusion.cpp build_info.cpp camera.cpp color.cpp embree_scene.cpp envmap.cpp filter.cpp
  host_rng.h host_scene.cpp image.cpp image_exr.cpp image_hdr.cpp image_internal.h image_png.cpp
  integrator.cpp lights.cpp materials.cpp paramdict.cpp parser.cpp ply.cpp progress.cpp render.cpp
  render_job.cpp sampling.cpp shapes.cpp textures.cpp tokenizer.cpp transform.cpp vpls.cpp
  caustics.cpp)
set(DMS_PBRT_HEADERS
  beam_diffusion.h build_info.h camera.h color.h embree_scene.h envmap.h file_loc.h filter.h
  host_scene.h image.h integrator.h lights.h materials.h paramdict.h parser.h ply.h progress.h
  render.h render_job.h sampling.h scene_description.h shapes.h textures.h tokenizer.h transform.h
  vpls.h
  caustics.h)
list(TRANSFORM DMS_PBRT_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/")
list(TRANSFORM DMS_PBRT_HEADERS PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/include/dms_pbrt/")
dms_require_listed(DIR "${CMAKE_CURRENT_SOURCE_DIR}"
  GLOBS src/*.cpp src/*.h include/*.h FILES ${DMS_PBRT_SOURCES} ${DMS_PBRT_HEADERS})

add_library(dms_pbrt STATIC ${DMS_PBRT_SOURCES} ${DMS_PBRT_HEADERS})
add_library(dms::pbrt ALIAS dms_pbrt)
target_compile_features(dms_pbrt PUBLIC cxx_std_20)
target_include_directories(dms_pbrt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dms_pbrt
  PUBLIC  dms::dms
  PRIVATE embree OpenEXR::OpenEXR PNG::PNG ZLIB::ZLIB TBB::tbb nlohmann_json::nlohmann_json dms_warnings)
# CGAL (header-only): the caustic photon map's kd-tree (caustics.cpp), as libdms's.
target_link_libraries(dms_pbrt PRIVATE $<BUILD_INTERFACE:CGAL::CGAL>)
target_compile_definitions(dms_pbrt PRIVATE
  DMS_EMBREE_VERSION="${embree_VERSION}" DMS_OPENEXR_VERSION="${OpenEXR_VERSION}"
  DMS_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
