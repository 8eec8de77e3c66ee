# The recipe codec: JSON ⇄ core options, canonical form, id. No HTTP here.
add_library(blendtile_recipe src/recipe_codec.cc)
add_library(blendtile::recipe ALIAS blendtile_recipe)
target_include_directories(blendtile_recipe PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(blendtile_recipe PUBLIC blendtile_core nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
