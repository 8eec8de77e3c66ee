# The maths: sources, filters, periodic component, Perlin noise, variants, maps, blends, metrics,
# resampling. The standard library, threads and kissfft (header-only) and nothing else; no file
# format (io/ holds those), which tests/core's nm check holds it to.
add_library(blendtile_core
  src/blend.cc
  src/layers.cc
  src/splat.cc
  src/fft.cc
  src/filters.cc
  src/gaussian.cc
  src/map.cc
  src/metrics.cc
  src/normalize.cc
  src/parallel.cc
  src/periodic_component.cc
  src/sample_allocator.cc
  src/perlin.cc
  src/resample.cc
  src/shade.cc
  src/stochastic.cc
  src/texture.cc
  src/tile.cc
  src/colour_tile.cc
  src/colour_map.cc
  src/seamless_layer.cc
  src/variants.cc
)
add_library(blendtile::core ALIAS blendtile_core)
# The shading loops' square roots vectorize only without errno, and marble's and wood's floors
# (a float's conversion to an integer, under a select) only without trapping math: nothing reads
# errno or the exception flags, and the results are IEEE's either way.
set_source_files_properties(src/shade.cc PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-fno-trapping-math")
target_include_directories(blendtile_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${KISSFFT_INCLUDE_DIR})
target_link_libraries(blendtile_core PUBLIC Threads::Threads)
# Consumers get C++20 with the target; the public headers use std::span.
target_compile_features(blendtile_core PUBLIC cxx_std_20)

include(GNUInstallDirs)
set_target_properties(blendtile_core PROPERTIES EXPORT_NAME core)
install(TARGETS blendtile_core EXPORT blendtileTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/blendtile DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
configure_file(blendtile-core.pc.in ${CMAKE_CURRENT_BINARY_DIR}/blendtile-core.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/blendtile-core.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
