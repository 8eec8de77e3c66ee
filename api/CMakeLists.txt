# The recipe codec: JSON ⇄ core options, canonical form, id. No HTTP here.
add_library(blendtile_recipe src/recipe_codec.cc)
add_library(blendtile::recipe ALIAS blendtile_recipe)
target_include_directories(blendtile_recipe PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(blendtile_recipe PUBLIC blendtile_core nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)

# The HTTP API layer: routes, parameters, problems. The OpenAPI document and the playground's
# static files are built in.
set(BLENDTILE_EMBEDDED
  openapi.yaml openapi_yaml
  playground/index.html playground_html
  playground/playground.js playground_js
  playground/playground.css playground_css)
set(EMBEDDED_SOURCES)
while(BLENDTILE_EMBEDDED)
  list(POP_FRONT BLENDTILE_EMBEDDED file function)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/embedded_${function}.cc)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/${file} -DOUT=${out}
            -DFUNCTION=${function} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_file.cmake
    DEPENDS ${file} embed_file.cmake)
  list(APPEND EMBEDDED_SOURCES ${out})
endwhile()
add_library(blendtile_api src/http_api.cc src/splat_routes.cc src/problem.cc src/query.cc
  src/shade_query.cc ${EMBEDDED_SOURCES})
target_include_directories(blendtile_api PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(blendtile_api PUBLIC blendtile_recipe blendtile_io PkgConfig::httplib)
