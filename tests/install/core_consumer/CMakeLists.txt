# A program outside the project that uses the installed maths library alone, with no file format.
cmake_minimum_required(VERSION 3.25)
project(blendtile_core_consumer LANGUAGES CXX)
find_package(blendtile 0.1 REQUIRED)
add_executable(core_consumer core_consumer.cc)
target_link_libraries(core_consumer PRIVATE blendtile::core)
