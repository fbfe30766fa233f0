# Smooth reconstruction (issue 13): footprint kernel, exact Voronoi sample areas, slab grain,
# several objects / several media (library), instanced translucent objects (host).
dms_add_test(test_footprint SOURCES test_footprint.cpp LIBS dms::dms LABELS core)
dms_add_test(test_sample_areas SOURCES test_sample_areas.cpp LIBS dms::dms LABELS core)
dms_add_test(test_grain SOURCES test_grain.cpp LIBS dms::dms LABELS core)
if(TARGET dms_pbrt)
  dms_add_test(test_instanced_translucent SOURCES test_instanced_translucent.cpp LIBS dms::pbrt LABELS host)
  # Spatially varying media from a textured subsurface reflectance (issue 15).
  dms_add_test(test_spatial_media SOURCES test_spatial_media.cpp LIBS dms::pbrt dms::dms LABELS host TIMEOUT 120)
endif()
