# An outside project that takes only libdms's diffusion part, as a path tracer that wants the
# BSSRDF would: find_package(dms COMPONENTS diffusion) must not need TBB (the install test
# configures this project with TBB disabled).
cmake_minimum_required(VERSION 3.22)
project(dms_consumer_diffusion LANGUAGES CXX)
find_package(dms 0.1 CONFIG REQUIRED COMPONENTS diffusion)
if(TARGET TBB::tbb)
  message(FATAL_ERROR "find_package(dms COMPONENTS diffusion) looked for TBB")
endif()
add_executable(consumer_diffusion main.cpp)
target_link_libraries(consumer_diffusion PRIVATE dms::diffusion)
