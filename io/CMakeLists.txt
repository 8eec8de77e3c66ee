# The file formats: image codecs (PNG through libpng, the rest through OpenImageIO in a module of
# its own), container checks, and the blend-map encoder with its hinted deflater.
add_library(blendtile_io
  src/cells_png.cc
  src/codec.cc
  src/colour_encode.cc
  src/container_check.cc
  src/hinted_deflate.cc
  src/map_encode.cc
  src/oiio_loader.cc
  src/page_populator.cc
  src/png_bands.cc
  src/plane_decode.cc
  src/png_codec.cc
  src/png_rows.cc
  src/png_writer.cc
  src/shade_encode.cc
  src/shade_palette.cc
)
add_library(blendtile::io ALIAS blendtile_io)
target_include_directories(blendtile_io
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(blendtile_io PUBLIC blendtile_core ${CMAKE_DL_LIBS}
  PRIVATE PkgConfig::libpng ZLIB::ZLIB PkgConfig::libdeflate)

# OpenImageIO lives in a module of its own, loaded on first use (src/oiio_backend.h). It uses the
# core's and this library's headers but links neither.
include(GNUInstallDirs)
set(BLENDTILE_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/blendtile)
# The module makes Images, so it carries its own copy of their allocator (the programs that load
# it export no symbols); both copies free each other's blocks alike.
add_library(blendtile_oiio MODULE src/oiio_module.cc
  ${PROJECT_SOURCE_DIR}/core/src/sample_allocator.cc)
target_include_directories(blendtile_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(blendtile_oiio PRIVATE PkgConfig::OpenImageIO)
set_target_properties(blendtile_oiio PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/blendtile)
target_compile_definitions(blendtile_io PRIVATE
  BLENDTILE_CODEC_MODULE_BUILD="$<TARGET_FILE:blendtile_oiio>"
  BLENDTILE_CODEC_MODULE_INSTALL="${CMAKE_INSTALL_FULL_LIBDIR}/blendtile/blendtile_oiio.so")
add_dependencies(blendtile_io blendtile_oiio)
install(TARGETS blendtile_oiio LIBRARY DESTINATION ${BLENDTILE_MODULE_DIR})

set_target_properties(blendtile_io PROPERTIES EXPORT_NAME io)
install(TARGETS blendtile_io EXPORT blendtileTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/blendtile DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
configure_file(blendtile-io.pc.in ${CMAKE_CURRENT_BINARY_DIR}/blendtile-io.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/blendtile-io.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
