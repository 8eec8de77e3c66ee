# Writes a text file into a C++ source as a raw string literal returned by FUNCTION():
#   cmake -DIN=file -DOUT=file.cc -DFUNCTION=name -P embed_file.cmake
file(READ ${IN} content)
string(FIND "${content}" ")blendtile_embed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw string delimiter")
endif()
file(WRITE ${OUT} "#include <string_view>\n\nnamespace blendtile::api {\n\n"
  "std::string_view ${FUNCTION}() {\n"
  "  static constexpr char kText[] = R\"blendtile_embed(${content})blendtile_embed\";\n"
  "  return {kText, sizeof(kText) - 1};\n}\n\n}  // namespace blendtile::api\n")
