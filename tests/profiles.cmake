# Diffusion profiles, Fresnel moments, measured media (issue 3) and the `dms_fit eval` command.
dms_add_test(test_fresnel SOURCES test_fresnel.cpp LIBS dms::dms LABELS core)
dms_add_test(test_profiles SOURCES test_profiles.cpp LIBS dms::dms LABELS core)
dms_add_test(test_media SOURCES test_media.cpp LIBS dms::dms LABELS core)

# Runs the built dms_fit (eval subcommand) and checks its JSON against reference values.
if(TARGET dms_fit)
  dms_add_test(test_dms_fit_eval SOURCES test_dms_fit_eval.cpp
               LIBS dms::dms nlohmann_json::nlohmann_json LABELS app)
  add_dependencies(test_dms_fit_eval dms_fit)
  target_compile_definitions(test_dms_fit_eval PRIVATE DMS_FIT_EXE="$<TARGET_FILE:dms_fit>")
endif()
# The oriented kernel: planar reduction, bounds by brute force, the sphere against Mitsuba.
dms_add_test(test_kernel_geometry SOURCES test_kernel_geometry.cpp LIBS dms::dms LABELS core)
