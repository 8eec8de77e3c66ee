add_library(blendtile_core
  src/blend.cc
  src/codec.cc
  src/container_check.cc
  src/fft.cc
  src/filters.cc
  src/map.cc
  src/metrics.cc
  src/normalize.cc
  src/parallel.cc
  src/periodic_component.cc
  src/perlin.cc
  src/texture.cc
  src/tile.cc
  src/variants.cc
)
add_library(blendtile::core ALIAS blendtile_core)
target_include_directories(blendtile_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${KISSFFT_INCLUDE_DIR})
target_link_libraries(blendtile_core PUBLIC Threads::Threads PRIVATE PkgConfig::OpenImageIO)
# Consumers get C++20 with the target; the public headers use std::span.
target_compile_features(blendtile_core PUBLIC cxx_std_20)

# Installed for embedding: the static library, its headers, a CMake package
# (find_package(blendtile) → blendtile::core) and a pkg-config file (static: `pkg-config --static`).
include(GNUInstallDirs)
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
