add_library(blendtile_core
  src/blend.cc
  src/codec.cc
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
