# A program outside the project that uses the installed libraries, as an embedding project would:
# the maths and the file formats.
cmake_minimum_required(VERSION 3.25)
project(blendtile_io_consumer LANGUAGES CXX)
find_package(blendtile 0.1 REQUIRED)
add_executable(io_consumer io_consumer.cc)
target_link_libraries(io_consumer PRIVATE blendtile::io)
