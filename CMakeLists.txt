cmake_minimum_required(VERSION 3.25)
project(blendtile VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BLENDTILE_BUILD_TESTS "Build the tests" ON)
option(BLENDTILE_BUILD_BENCH "Build the benchmarks" ON)
set(BLENDTILE_SANITIZE "" CACHE STRING "Sanitizers: '', 'address' (ASan+UBSan) or 'thread' (TSan)")
option(BLENDTILE_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)

# Results must be byte-identical across machines and thread counts: no fast-math, no FMA
# contraction that would change rounding between the fast and the plain paths.
add_compile_options(-Wall -Wextra -fno-fast-math -ffp-contract=off)
if(BLENDTILE_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(BLENDTILE_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT BLENDTILE_SANITIZE STREQUAL "")
  message(FATAL_ERROR "BLENDTILE_SANITIZE must be '', 'address' or 'thread'")
endif()

if(BLENDTILE_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BLENDTILE_BUILD_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Threads REQUIRED)
# Debian's OpenImageIOConfig.cmake names /usr/include/opencv4, which only exists with OpenCV's
# headers installed; the pkg-config file has no such reference.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(libpng REQUIRED IMPORTED_TARGET libpng16)
find_package(ZLIB REQUIRED)
# libdeflate for its checksums: zlib's Adler-32 is scalar, a sixth of a map's encoding.
pkg_check_modules(libdeflate REQUIRED IMPORTED_TARGET libdeflate)
# cpp-httplib is a compiled library in Debian; its pkg-config file adds the OpenSSL, zlib and
# Brotli defines that its header must be compiled with.
pkg_check_modules(httplib REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_path(KISSFFT_INCLUDE_DIR kissfft.hh PATH_SUFFIXES kissfft REQUIRED)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(api)
add_subdirectory(cli)
add_subdirectory(server)

include(GNUInstallDirs)
install(TARGETS blendtile blendtile-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Installed for embedding: the two static libraries and their headers, a CMake package
# (find_package(blendtile) → blendtile::core, blendtile::io) and a pkg-config file for each
# (blendtile-core, blendtile-io; static: `pkg-config --static`).
include(CMakePackageConfigHelpers)
set(BLENDTILE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/blendtile)
install(EXPORT blendtileTargets NAMESPACE blendtile:: DESTINATION ${BLENDTILE_CMAKE_DIR})
configure_package_config_file(cmake/blendtileConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/blendtileConfig.cmake INSTALL_DESTINATION ${BLENDTILE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/blendtileConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/blendtileConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/blendtileConfigVersion.cmake DESTINATION ${BLENDTILE_CMAKE_DIR})

if(BLENDTILE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BLENDTILE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BLENDTILE_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
