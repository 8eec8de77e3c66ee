# Writes the OpenAPI document into a C++ source file as a raw string literal.
file(READ ${IN} content)
file(WRITE ${OUT} "#include \"blendtile/api/http_api.h\"\n\nnamespace blendtile::api {\n\n"
  "std::string_view openapi_yaml() {\n  static constexpr char kDocument[] = R\"openapi(${content})openapi\";\n"
  "  return {kDocument, sizeof(kDocument) - 1};\n}\n\n}  // namespace blendtile::api\n")
