# The recipe codec: JSON ⇄ core options, canonical form, id. No HTTP here.
add_library(blendtile_recipe src/recipe_codec.cc)
add_library(blendtile::recipe ALIAS blendtile_recipe)
target_include_directories(blendtile_recipe PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(blendtile_recipe PUBLIC blendtile_core nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)

# The HTTP API layer: routes, parameters, problems. The OpenAPI document is built in.
set(OPENAPI_CC ${CMAKE_CURRENT_BINARY_DIR}/openapi_yaml.cc)
add_custom_command(OUTPUT ${OPENAPI_CC}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/openapi.yaml -DOUT=${OPENAPI_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  DEPENDS openapi.yaml embed_openapi.cmake)
add_library(blendtile_api src/http_api.cc src/problem.cc src/query.cc ${OPENAPI_CC})
target_include_directories(blendtile_api PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(blendtile_api PUBLIC blendtile_recipe PkgConfig::httplib)
