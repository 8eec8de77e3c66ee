# A program outside the project that uses the installed library, as an embedding project would.
cmake_minimum_required(VERSION 3.25)
project(blendtile_consumer LANGUAGES CXX)
find_package(blendtile 0.1 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE blendtile::core)
