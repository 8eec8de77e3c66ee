add_library(blendtile_core
  src/blend.cc
  src/codec.cc
  src/container_check.cc
  src/fft.cc
  src/filters.cc
  src/hinted_deflate.cc
  src/map.cc
  src/map_encode.cc
  src/metrics.cc
  src/normalize.cc
  src/oiio_loader.cc
  src/parallel.cc
  src/periodic_component.cc
  src/perlin.cc
  src/png_codec.cc
  src/texture.cc
  src/tile.cc
  src/variants.cc
)
add_library(blendtile::core ALIAS blendtile_core)
target_include_directories(blendtile_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${KISSFFT_INCLUDE_DIR})
target_link_libraries(blendtile_core PUBLIC Threads::Threads ${CMAKE_DL_LIBS}
  PRIVATE PkgConfig::libpng ZLIB::ZLIB PkgConfig::libdeflate)

# OpenImageIO lives in a module of its own, loaded on first use (src/oiio_backend.h).
include(GNUInstallDirs)
set(BLENDTILE_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/blendtile)
add_library(blendtile_oiio MODULE src/oiio_module.cc)
target_include_directories(blendtile_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(blendtile_oiio PRIVATE PkgConfig::OpenImageIO)
set_target_properties(blendtile_oiio PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/blendtile)
target_compile_definitions(blendtile_core PRIVATE
  BLENDTILE_CODEC_MODULE_BUILD="$<TARGET_FILE:blendtile_oiio>"
  BLENDTILE_CODEC_MODULE_INSTALL="${CMAKE_INSTALL_FULL_LIBDIR}/blendtile/blendtile_oiio.so")
add_dependencies(blendtile_core blendtile_oiio)
install(TARGETS blendtile_oiio LIBRARY DESTINATION ${BLENDTILE_MODULE_DIR})
# Consumers get C++20 with the target; the public headers use std::span.
target_compile_features(blendtile_core PUBLIC cxx_std_20)

# Installed for embedding: the static library, its headers, a CMake package
# (find_package(blendtile) → blendtile::core) and a pkg-config file (static: `pkg-config --static`).
include(CMakePackageConfigHelpers)
set_target_properties(blendtile_core PROPERTIES EXPORT_NAME core)
install(TARGETS blendtile_core EXPORT blendtileTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/blendtile DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(BLENDTILE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/blendtile)
install(EXPORT blendtileTargets NAMESPACE blendtile:: DESTINATION ${BLENDTILE_CMAKE_DIR})
configure_package_config_file(blendtileConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/blendtileConfig.cmake INSTALL_DESTINATION ${BLENDTILE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/blendtileConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/blendtileConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/blendtileConfigVersion.cmake DESTINATION ${BLENDTILE_CMAKE_DIR})
configure_file(blendtile.pc.in ${CMAKE_CURRENT_BINARY_DIR}/blendtile.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/blendtile.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
