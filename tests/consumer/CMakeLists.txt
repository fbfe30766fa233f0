# A tiny outside project: links libdms exactly as another renderer would.
cmake_minimum_required(VERSION 3.22)
project(dms_consumer LANGUAGES CXX)
find_package(dms 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dms::dms)
