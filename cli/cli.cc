#include "cli.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "blendtile/api/recipe_codec.h"
#include "blendtile/blend.h"
#include "blendtile/codec.h"
#include "blendtile/colour_encode.h"
#include "blendtile/colour_map.h"
#include "blendtile/layers.h"
#include "blendtile/map.h"
#include "blendtile/map_encode.h"
#include "blendtile/metrics.h"
#include "blendtile/parallel.h"
#include "blendtile/plane_decode.h"
#include "blendtile/seamless_layer.h"
#include "blendtile/shade.h"
#include "blendtile/shade_encode.h"
#include "blendtile/splat.h"
#include "blendtile/texture.h"
#include "blendtile/tile.h"

namespace blendtile::cli {
namespace {

using nlohmann::json;

// Offline use may take larger inputs than the service allows by default.
constexpr int64_t kMaxTexturePixels = int64_t{1} << 28;
constexpr int64_t kMaxMapPixels = int64_t{1} << 32;

// The flags shared by every command that makes a tile. Numbers are kept as given and put into the
// recipe JSON only when the flag was used, so the recipe codec does every check and names the
// field.
struct TileFlags {
  bool perlin = false;
  std::string texture;
  std::string recipe_file;
  uint64_t seed = 0;
  int frequency = 0, octaves = 0, lacunarity = 0, levels = 0, variants = 0, border = 0;
  double gain = 0;
  std::string size, basis, mode, normalize, channel, fit;
  bool no_periodize = false;
  int threads = 0;
  struct IntFlag {
    const char* field;
    int* value;
    CLI::Option* option;
  };
  std::vector<IntFlag> ints;
  CLI::Option* seed_flag = nullptr;
  CLI::Option* gain_flag = nullptr;
  CLI::Option* perlin_flag = nullptr;
};

struct OutputFlags {
  std::string out;
  int bits = 0;  // 0: the format's default
  int compression = 6;
  bool json = false;
};

void add_tile_flags(CLI::App& app, TileFlags& f) {
  f.perlin_flag = app.add_flag("--perlin", f.perlin, "Periodic Perlin noise as the source");
  auto* tex = app.add_option("--texture", f.texture, "An image file as the source");
  f.perlin_flag->excludes(tex);
  app.add_option("--recipe", f.recipe_file, "A recipe JSON file; flags given override its fields");
  f.seed_flag = app.add_option("--seed", f.seed, "Seed of the noise and the variants (0)");
  f.gain_flag = app.add_option("--gain", f.gain, "Perlin gain (0.5)");
  auto add_int = [&](const char* field, const char* flag, int* value, const char* help) {
    f.ints.push_back({field, value, app.add_option(flag, *value, help)});
  };
  add_int("frequency", "--frequency", &f.frequency, "Perlin cells across the tile (4)");
  add_int("octaves", "--octaves", &f.octaves, "Perlin octaves (5)");
  add_int("lacunarity", "--lacunarity", &f.lacunarity, "Perlin lacunarity, integer (2)");
  add_int("levels", "--levels", &f.levels, "Filter levels; 0 is the source alone (1)");
  add_int("variants", "--variants", &f.variants, "Tiles sharing one border band (1)");
  add_int("border", "--border", &f.border, "Shared border band in pixels (size/8)");
  app.add_option("--size", f.size, "N or WxH (Perlin: 256; texture: its own size)");
  app.add_flag("--no-periodize", f.no_periodize,
               "Skip the periodic component (the paper's method)");
  app.add_option("--basis", f.basis, "bspline2 | sinc");
  app.add_option("--mode", f.mode, "lowpass | bandpass");
  app.add_option("--normalize", f.normalize, "range | histogram | none");
  app.add_option("--channel", f.channel, "luma | r | g | b | a | rgb | rgba (colour)");
  app.add_option("--fit", f.fit, "crop | resize");
  app.add_option("--threads", f.threads, "Worker threads; 0 is one per core. Output is the same");
}

void add_output_flags(CLI::App& app, OutputFlags& o) {
  app.add_option("-o,--output", o.out, "Output file: .png .tif .tiff .exr .jpg or .f32")
      ->required();
  app.add_option("--bits", o.bits, "8 | 16 | 32 (by format; default 8, exr 16, f32 32)");
  app.add_option("--compression", o.compression, "PNG zlib level 0-9 (6)");
  app.add_flag("--json", o.json, "Print the id, sizes and metrics as JSON");
}

Result<std::pair<int, int>> parse_size(const std::string& s) {
  try {
    size_t used = 0;
    const size_t x = s.find('x');
    const int w = std::stoi(s.substr(0, x), &used);
    if (used != (x == std::string::npos ? s.size() : x)) throw std::invalid_argument(s);
    if (x == std::string::npos) return std::pair{w, w};
    const std::string rest = s.substr(x + 1);
    const int h = std::stoi(rest, &used);
    if (used != rest.size()) throw std::invalid_argument(s);
    return std::pair{w, h};
  } catch (const std::exception&) {
    return Status::InvalidArgument("size", "'" + s + "' is not N or WxH");
  }
}

// What a tile command works from: the recipe, its id and the texture's planes it needs
// (make_tiles' texture_planes; empty for Perlin noise).
struct Source {
  api::Recipe recipe;
  std::string id;
  std::vector<Plane> texture_planes;
};

Result<Source> load_source(const TileFlags& f) {
  json o = json::object();
  if (!f.recipe_file.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(Bytes text, read_file(f.recipe_file));
    o = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
    if (o.is_discarded() || !o.is_object()) {
      return Status::InvalidArgument("recipe", "'" + f.recipe_file + "' is not a JSON object");
    }
  }
  if (f.perlin) o["source"] = "perlin";
  Source src;
  FileBytes file;
  std::span<const unsigned char> bytes;
  ImageHeader header;
  if (!f.texture.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(file, map_file(f.texture));
    bytes = file.bytes();
    const std::string sha = api::sha256_hex(bytes);
    if (o.contains("texture") && o["texture"] != sha) {
      return Status::InvalidArgument("texture",
                                     "the recipe names another texture than '" + f.texture + "'");
    }
    o["source"] = "texture";
    o["texture"] = sha;
    // The header gives the size the recipe resolves against; the pixels are decoded after,
    // into only what the resolved recipe needs.
    BLENDTILE_ASSIGN_OR_RETURN(header, read_header(bytes));
  } else if (o.value("source", "") == "texture") {
    return Status::InvalidArgument("texture", "a texture recipe needs --texture FILE");
  }
  if (!o.contains("source"))
    return Status::InvalidArgument("source", "give --perlin or --texture FILE");

  for (const auto& flag : f.ints) {
    if (flag.option->count() > 0) o[flag.field] = *flag.value;
  }
  if (f.seed_flag->count() > 0) o["seed"] = f.seed;
  if (f.gain_flag->count() > 0) o["gain"] = f.gain;
  if (!f.size.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(auto wh, parse_size(f.size));
    o["width"] = wh.first;
    o["height"] = wh.second;
  }
  if (f.no_periodize) o["periodize"] = false;
  for (auto [field, value] : {std::pair{"basis", &f.basis},
                              {"mode", &f.mode},
                              {"normalize", &f.normalize},
                              {"channel", &f.channel},
                              {"fit", &f.fit}}) {
    if (!value->empty()) o[field] = *value;
  }

  BLENDTILE_ASSIGN_OR_RETURN(src.recipe, api::recipe_from_json(o));
  BLENDTILE_RETURN_IF_ERROR(api::resolve(src.recipe, header.width, header.height));
  src.id = api::recipe_id(src.recipe);
  if (!f.texture.empty()) {
    const TileRecipe& t = src.recipe.tile;
    DecodeOptions decode;
    decode.max_pixels = kMaxTexturePixels;
    std::optional<CentreCrop> crop;
    if (crops_centre_only(t)) crop = CentreCrop{t.width, t.height};
    BLENDTILE_ASSIGN_OR_RETURN(src.texture_planes, decode_planes(bytes, t.channel, crop, decode));
  }
  return src;
}

Result<EncodeOptions> encode_options(const OutputFlags& o) {
  EncodeOptions e;
  Result<Format> format = format_from_path(o.out);
  if (!format.ok()) return Status::InvalidArgument("output", format.status().message());
  e.format = *format;
  e.bits = o.bits != 0 ? o.bits : e.format == Format::kExr ? 16 : e.format == Format::kRaw ? 32 : 8;
  e.compression = o.compression;
  return e;
}

Status write_plane(const Plane& p, const std::string& path, const EncodeOptions& e) {
  return encode_rows_to_file(
      path, p.width(), p.height(), 1,
      [&](int y, float* row) { std::copy_n(p.row(y), p.width(), row); }, e);
}

Status run_tile(const TileFlags& f, const OutputFlags& o, int variant,
                const std::string& source_out) {
  BLENDTILE_ASSIGN_OR_RETURN(Source src, load_source(f));
  BLENDTILE_ASSIGN_OR_RETURN(EncodeOptions e, encode_options(o));
  if (variant < 0 || variant >= src.recipe.tile.variants) {
    return Status::InvalidArgument(
        "variant",
        "must be from 0 to variants − 1 (" + std::to_string(src.recipe.tile.variants - 1) + ")");
  }
  BLENDTILE_ASSIGN_OR_RETURN(
      TileSet set, make_tiles(src.recipe.tile, std::move(src.texture_planes), {.metrics = o.json}));
  // Colour tiles encode as the server does (colour_encode.h), so the bytes are the same.
  const bool colour = set.channels() > 1;
  BLENDTILE_RETURN_IF_ERROR(colour
                                ? encode_image_rows_to_file(o.out, tile_image_rows(set, variant), e)
                                : write_plane(set.variants[variant], o.out, e));
  if (!source_out.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(EncodeOptions se,
                               encode_options(OutputFlags{source_out, o.bits, o.compression}));
    BLENDTILE_RETURN_IF_ERROR(colour
                                  ? encode_image_rows_to_file(source_out, tile_source_rows(set), se)
                                  : write_plane(set.source, source_out, se));
  }
  if (o.json) {
    std::cout << json{{"id", src.id},
                      {"recipe", api::to_json(src.recipe)},
                      {"width", src.recipe.tile.width},
                      {"height", src.recipe.tile.height},
                      {"variant", variant},
                      {"metrics", api::metrics_json(set.metrics)},
                      {"output", o.out}}
                     .dump(2)
              << "\n";
  }
  return Status::Ok();
}

struct MapFlags {
  int width = 0, height = 0;
  int64_t x = 0, y = 0;
  uint64_t seed = 0;
  std::string arrangement = "cells";
  std::optional<int> patch;  // left out: half the tile's shorter side
  std::string sharpness = "1";
};

void add_map_flags(CLI::App& app, MapFlags& m) {
  app.add_option("--width", m.width, "Map width in pixels")->required();
  app.add_option("--height", m.height, "Map height in pixels")->required();
  app.add_option("--x", m.x, "Plane x of the map's top-left pixel (0)");
  app.add_option("--y", m.y, "Plane y of the map's top-left pixel (0)");
  app.add_option("--arrangement-seed", m.seed, "Seed of the variant arrangement (0)");
  app.add_option("--arrangement", m.arrangement,
                 "cells (the tile's variants on a grid) or stochastic (blended patches that never "
                 "repeat) (cells)");
  app.add_option(
      "--patch", m.patch,
      "Stochastic: the triangles' side in pixels, 4-16384 (half the tile's shorter side)");
  app.add_option("--sharpness", m.sharpness,
                 "Stochastic: exponent of the blending weights, 0.5-16; larger shows each patch "
                 "over more of its triangles (1)");
}

Result<MapOptions> map_options(const MapFlags& m) {
  MapOptions opts{m.width, m.height, m.x, m.y, m.seed};
  if (!arrangement_from_name(m.arrangement, &opts.arrangement)) {
    return Status::InvalidArgument("arrangement",
                                   "must be cells or stochastic, not '" + m.arrangement + "'");
  }
  if (m.patch.has_value()) {
    // 0 is MapOptions' "left out", not a side: refused as the server refuses patch=0.
    if (*m.patch == 0) {
      return Status::InvalidArgument("patch", "must be between " + std::to_string(kMinPatch) +
                                                  " and " + std::to_string(kMaxPatch) + " pixels");
    }
    opts.patch = *m.patch;
  }
  // Read as the server reads its query (a double, then to float), so the same text gives the
  // same float, and the same bytes, on both.
  double sharpness = 0.0;
  const char* end = m.sharpness.data() + m.sharpness.size();
  if (auto [p, ec] = std::from_chars(m.sharpness.data(), end, sharpness);
      ec != std::errc() || p != end) {
    return Status::InvalidArgument("sharpness", "'" + m.sharpness + "' is not a number");
  }
  opts.sharpness = static_cast<float>(sharpness);
  BLENDTILE_RETURN_IF_ERROR(validate(opts, kMaxMapPixels));
  return opts;
}

// The tile set's size against what a stochastic map takes.
Status check_map_tiles(const TileSet& set, const MapOptions& opts) {
  if (opts.arrangement != Arrangement::kStochastic) return Status::Ok();
  return check_stochastic_tiles(set.variants[0].width(), set.variants[0].height(),
                                static_cast<int>(set.variants.size()));
}

Status run_map(const TileFlags& f, const OutputFlags& o, const MapFlags& m) {
  BLENDTILE_ASSIGN_OR_RETURN(Source src, load_source(f));
  BLENDTILE_ASSIGN_OR_RETURN(EncodeOptions e, encode_options(o));
  BLENDTILE_ASSIGN_OR_RETURN(MapOptions opts, map_options(m));
  BLENDTILE_ASSIGN_OR_RETURN(
      TileSet set, make_tiles(src.recipe.tile, std::move(src.texture_planes), {.metrics = false}));
  BLENDTILE_RETURN_IF_ERROR(check_map_tiles(set, opts));
  if (set.channels() > 1) {
    if (opts.arrangement == Arrangement::kStochastic) {
      BLENDTILE_RETURN_IF_ERROR(
          check_colour_stochastic_tiles(set.variants[0].width(), set.variants[0].height(),
                                        static_cast<int>(set.variants.size()), set.channels()));
    }
    BLENDTILE_RETURN_IF_ERROR(encode_colour_map_to_file(o.out, set, opts, e));
  } else {
    BLENDTILE_RETURN_IF_ERROR(encode_map_to_file(o.out, set.variants, opts, e));
  }
  if (o.json) {
    json out{{"id", src.id}, {"width", opts.width}, {"height", opts.height},
             {"x", opts.x},  {"y", opts.y},         {"output", o.out}};
    if (opts.arrangement == Arrangement::kStochastic) {
      out["arrangement"] = arrangement_name(opts.arrangement);
      out["patch"] = effective_patch(opts, set.variants[0].width(), set.variants[0].height());
      out["sharpness"] = opts.sharpness;
    }
    std::cout << out.dump(2) << "\n";
  }
  return Status::Ok();
}

struct BlendFlags {
  std::string a, b;
  double threshold = 0.5, softness = 0.2;
  std::vector<std::string> layers;  // N-layer form: image files
  std::string thresholds;           // t1,t2,…; empty: evenly spaced
  bool seamless = false;
  bool threshold_given = false, thresholds_given = false;  // as the command line gave them
};

Result<Image> load_image(const std::string& path, const std::string& field) {
  Result<FileBytes> file = map_file(path);
  if (!file.ok()) return Status::InvalidArgument(Field(field), file.status().message());
  DecodeOptions decode;
  decode.max_pixels = kMaxTexturePixels;
  Result<Image> image = decode_image(file->bytes(), decode);
  if (!image.ok())
    return Status::InvalidArgument(Field(field), "'" + path + "': " + image.status().message());
  return image;
}

// N layers' options from the flags: thresholds read as the server reads its query.
Result<LayerOptions> layer_options(int layers, const std::string& thresholds, double softness) {
  LayerOptions o;
  o.layers = layers;
  o.softness = softness;
  if (!thresholds.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(o.thresholds, parse_thresholds(thresholds));
  }
  BLENDTILE_RETURN_IF_ERROR(resolve(o));
  return o;
}

Status run_layer_blend(const TileFlags& f, const OutputFlags& o, const MapFlags& m,
                       const BlendFlags& bf) {
  if (!bf.a.empty() || !bf.b.empty()) {
    return Status::InvalidArgument("layers", "give --layers or --a and --b, not both");
  }
  if (bf.threshold_given) {
    return Status::InvalidArgument(
        "threshold", "belongs to the two-layer form; with --layers give --thresholds");
  }
  BLENDTILE_ASSIGN_OR_RETURN(Source src, load_source(f));
  BLENDTILE_ASSIGN_OR_RETURN(EncodeOptions e, encode_options(o));
  BLENDTILE_ASSIGN_OR_RETURN(MapOptions opts, map_options(m));
  BLENDTILE_ASSIGN_OR_RETURN(LayerOptions layers, layer_options(static_cast<int>(bf.layers.size()),
                                                                bf.thresholds, bf.softness));
  std::vector<Image> images;
  for (const std::string& path : bf.layers) {
    BLENDTILE_ASSIGN_OR_RETURN(Image image, load_image(path, "layers"));
    images.push_back(std::move(image));
  }
  BLENDTILE_ASSIGN_OR_RETURN(
      TileSet set, make_tiles(src.recipe.tile, std::move(src.texture_planes), {.metrics = false}));
  BLENDTILE_RETURN_IF_ERROR(check_map_tiles(set, opts));
  std::vector<BlendLayer> blend_layers;
  for (const Image& image : images) blend_layers.push_back({&image, {}});
  WeightRows weights({set.variants, nullptr}, opts, layers);
  LayerBlendRows rows(weights, blend_layers);
  return encode_rows_to_file(
      o.out, opts.width, opts.height, rows.channels(), [&](int y, float* row) { rows.row(y, row); },
      e);
}

Status run_blend(const TileFlags& f, const OutputFlags& o, const MapFlags& m,
                 const BlendFlags& bf) {
  if (!bf.layers.empty()) return run_layer_blend(f, o, m, bf);
  if (bf.thresholds_given) return Status::InvalidArgument("thresholds", "belongs to --layers");
  if (bf.a.empty() || bf.b.empty()) {
    const std::string detail = "give --a and --b, or --layers";
    return bf.a.empty() ? Status::InvalidArgument("a", detail)
                        : Status::InvalidArgument("b", detail);
  }
  BLENDTILE_ASSIGN_OR_RETURN(Source src, load_source(f));
  BLENDTILE_ASSIGN_OR_RETURN(EncodeOptions e, encode_options(o));
  BLENDTILE_ASSIGN_OR_RETURN(MapOptions opts, map_options(m));
  const BlendOptions blend{bf.threshold, bf.softness};
  BLENDTILE_RETURN_IF_ERROR(validate(blend));
  BLENDTILE_ASSIGN_OR_RETURN(Image a, load_image(bf.a, "a"));
  BLENDTILE_ASSIGN_OR_RETURN(Image b, load_image(bf.b, "b"));
  if (bf.seamless) {
    for (auto [layer, field] : {std::pair{&a, "a"}, {&b, "b"}}) {
      Result<Image> repeatable = seamless_layer(*layer);
      if (!repeatable.ok()) {
        return Status::InvalidArgument(Field(std::string_view(field)),
                                       repeatable.status().message());
      }
      *layer = std::move(*repeatable);
    }
  }
  BLENDTILE_ASSIGN_OR_RETURN(
      TileSet set, make_tiles(src.recipe.tile, std::move(src.texture_planes), {.metrics = false}));
  BLENDTILE_RETURN_IF_ERROR(check_map_tiles(set, opts));
  BlendRows rows(set.variants, opts, a, b, blend);
  return encode_rows_to_file(
      o.out, opts.width, opts.height, rows.channels(), [&](int y, float* row) { rows.row(y, row); },
      e);
}

struct SplatFlags {
  int layers = 4;
  std::string thresholds;
  double softness = 0.2;
  int part = 0, layer = 0;         // 0: not given
  std::vector<std::string> tiles;  // height splat: one recipe file per layer
  double depth = 0.2;
  // The threshold splat's flags the command line gave, which a height splat refuses.
  std::vector<std::string> threshold_flags_given;
  bool depth_given = false;  // which only a height splat takes
};

Status run_splat(const TileFlags& f, const OutputFlags& o, const MapFlags& m,
                 const SplatFlags& sf) {
  BLENDTILE_ASSIGN_OR_RETURN(EncodeOptions e, encode_options(o));
  if (e.format == Format::kJpeg) {
    return Status::InvalidArgument("output", "splat maps are png, tiff, exr or raw: jpeg is lossy");
  }
  if (e.format == Format::kExr) {
    if (o.bits == 0) e.bits = 32;
    if (e.bits != 32) return Status::InvalidArgument("bits", kSplatExrBits);
  }
  BLENDTILE_ASSIGN_OR_RETURN(MapOptions opts, map_options(m));
  if (sf.part != 0 && sf.layer != 0) {
    return Status::InvalidArgument("layer", "give --part or --layer, not both");
  }
  const SplatSelection selection{sf.part != 0 ? sf.part : 1, sf.layer};
  std::vector<TileSet> sets;
  std::optional<WeightRows> weights;
  if (!sf.tiles.empty()) {
    if (sf.tiles.size() < kMinLayers || sf.tiles.size() > kMaxLayers) {
      return Status::InvalidArgument("tiles", "give from 2 to 8 recipe files");
    }
    if (!sf.threshold_flags_given.empty()) {
      const std::string& flag = sf.threshold_flags_given[0];
      return Status::InvalidArgument(Field(std::string_view(flag).substr(2)),
                                     "belongs to the threshold splat, not --tiles (height)");
    }
    BLENDTILE_RETURN_IF_ERROR(validate_depth(sf.depth));
    for (const std::string& recipe : sf.tiles) {
      TileFlags each = f;
      each.recipe_file = recipe;
      BLENDTILE_ASSIGN_OR_RETURN(Source src, load_source(each));
      BLENDTILE_ASSIGN_OR_RETURN(
          TileSet set,
          make_tiles(src.recipe.tile, std::move(src.texture_planes), {.metrics = false}));
      BLENDTILE_RETURN_IF_ERROR(check_map_tiles(set, opts));
      sets.push_back(std::move(set));
    }
    std::vector<MapTiles> heights;
    for (const TileSet& set : sets) heights.push_back({set.variants, nullptr});
    weights.emplace(heights, opts, sf.depth);
  } else {
    if (sf.depth_given) return Status::InvalidArgument("depth", "belongs to --tiles (height)");
    BLENDTILE_ASSIGN_OR_RETURN(LayerOptions layers,
                               layer_options(sf.layers, sf.thresholds, sf.softness));
    BLENDTILE_ASSIGN_OR_RETURN(Source src, load_source(f));
    BLENDTILE_ASSIGN_OR_RETURN(
        TileSet set,
        make_tiles(src.recipe.tile, std::move(src.texture_planes), {.metrics = false}));
    BLENDTILE_RETURN_IF_ERROR(check_map_tiles(set, opts));
    sets.push_back(std::move(set));
    weights.emplace(MapTiles{sets[0].variants, nullptr}, opts, layers);
  }
  BLENDTILE_RETURN_IF_ERROR(validate(selection, weights->layers()));
  BLENDTILE_RETURN_IF_ERROR(validate(e, selection.channels()));
  const bool float_format = e.format == Format::kExr || e.format == Format::kRaw || e.bits == 32;
  SplatRows rows(*weights, selection, splat_scale(float_format, e.bits));
  return encode_rows_to_file(
      o.out, opts.width, opts.height, rows.channels(), [&](int y, float* row) { rows.row(y, row); },
      e);
}

// The function options as text, read as the server reads its query (from_chars), so the same
// text gives the same options, and the same bytes, on both.
struct ShadeFlags {
  std::string fn;
  std::string stops, frequency, strength, cover, softness, convention;
};

Result<double> number_flag(const std::string& text, Field field, double lo, double hi) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  if (auto [p, ec] = std::from_chars(text.data(), end, value); ec != std::errc() || p != end) {
    return Status::InvalidArgument(field, "'" + text + "' is not a number");
  }
  if (!(value >= lo && value <= hi)) {
    return Status::InvalidArgument(
        field, "must be a number from " + json(lo).dump() + " to " + json(hi).dump());
  }
  return value;
}

Result<ShadeOptions> shade_options(const ShadeFlags& f) {
  ShadeOptions o;
  if (!shade_function_from_name(f.fn, &o.function)) {
    return Status::InvalidArgument(
        "fn", "must be ramp, marble, wood, clouds or normal, not '" + f.fn + "'");
  }
  for (auto [name, value] : {std::pair{"stops", &f.stops},
                             {"frequency", &f.frequency},
                             {"strength", &f.strength},
                             {"cover", &f.cover},
                             {"softness", &f.softness},
                             {"convention", &f.convention}}) {
    if (!value->empty() && !shade_option_applies(o.function, name)) {
      return Status::InvalidArgument(Field(std::string_view(name)),
                                     "does not apply to --fn " + f.fn);
    }
  }
  if (!f.stops.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(o.stops, parse_stops(f.stops));
  }
  if (!f.frequency.empty()) {
    int frequency = 0;
    const char* end = f.frequency.data() + f.frequency.size();
    if (auto [p, ec] = std::from_chars(f.frequency.data(), end, frequency);
        ec != std::errc() || p != end || frequency < kMinShadeFrequency ||
        frequency > kMaxShadeFrequency) {
      return Status::InvalidArgument("frequency", "must be an integer from 1 to 256");
    }
    o.frequency = frequency;
  }
  if (!f.strength.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(o.strength,
                               number_flag(f.strength, "strength", 0.0, kMaxShadeStrength));
  }
  if (!f.cover.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(o.cover, number_flag(f.cover, "cover", 0, 1));
  }
  if (!f.softness.empty()) {
    BLENDTILE_ASSIGN_OR_RETURN(o.softness, number_flag(f.softness, "softness", 0, 1));
  }
  if (f.convention == "directx") {
    o.convention = NormalConvention::kDirectX;
  } else if (!f.convention.empty() && f.convention != "opengl") {
    return Status::InvalidArgument("convention", "must be opengl or directx");
  }
  o = resolved(o);
  BLENDTILE_RETURN_IF_ERROR(validate(o));
  return o;
}

Status run_shade(const TileFlags& f, const OutputFlags& o, const MapFlags& m,
                 const ShadeFlags& sf) {
  BLENDTILE_ASSIGN_OR_RETURN(ShadeOptions shade, shade_options(sf));
  BLENDTILE_ASSIGN_OR_RETURN(Source src, load_source(f));
  BLENDTILE_ASSIGN_OR_RETURN(EncodeOptions e, encode_options(o));
  BLENDTILE_RETURN_IF_ERROR(validate(e, kShadeChannels));
  BLENDTILE_ASSIGN_OR_RETURN(MapOptions opts, map_options(m));
  BLENDTILE_ASSIGN_OR_RETURN(
      TileSet set, make_tiles(src.recipe.tile, std::move(src.texture_planes), {.metrics = false}));
  BLENDTILE_RETURN_IF_ERROR(check_map_tiles(set, opts));
  BLENDTILE_RETURN_IF_ERROR(encode_shade_to_file(o.out, set.variants, opts, shade, e));
  if (o.json) {
    std::cout << json{{"id", src.id},          {"width", opts.width},
                      {"height", opts.height}, {"x", opts.x},
                      {"y", opts.y},           {"fn", shade_function_name(shade.function)},
                      {"output", o.out}}
                     .dump(2)
              << "\n";
  }
  return Status::Ok();
}

Status run_score(const std::string& path) {
  Result<FileBytes> file = map_file(path);
  if (!file.ok()) return Status::InvalidArgument("file", file.status().message());
  DecodeOptions decode;
  decode.max_pixels = kMaxTexturePixels;
  Result<std::vector<Plane>> planes =
      decode_planes(file->bytes(), Channel::kLuma, std::nullopt, decode);
  if (!planes.ok())
    return Status::InvalidArgument("file", "'" + path + "': " + planes.status().message());
  const Plane& luma = (*planes)[0];
  if (luma.width() < 2 || luma.height() < 2) {
    return Status::InvalidArgument("file", "a seam score needs at least 2x2 pixels");
  }
  std::cout << json{{"file", path},
                    {"width", luma.width()},
                    {"height", luma.height()},
                    {"seam_score", seam_score(luma)}}
                   .dump(2)
            << "\n";
  return Status::Ok();
}

int fail(const std::string& message) {
  std::cerr << "blendtile: " << message << "\n";
  return 1;
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{"blendtile: seamless, repeatable blend tiles, tiled maps and blends"};
  app.require_subcommand(1);
  // Each command owns its flags: CLI11 binds an option to one variable.
  TileFlags tile_flags, map_flags, blend_flags, splat_flags, shade_flags;
  OutputFlags tile_out, map_out, blend_out, splat_out, shade_out;
  MapFlags map_area, blend_area, splat_area, shade_area;
  BlendFlags bf;
  SplatFlags sf;
  ShadeFlags hf;
  int variant = 0;
  std::string source_out, score_file;

  CLI::App* tile = app.add_subcommand("tile", "Make a repeatable tile");
  add_tile_flags(*tile, tile_flags);
  add_output_flags(*tile, tile_out);
  tile->add_option("--variant", variant, "Which variant to write (0)");
  tile->add_option("--source-out", source_out, "Also write the unprocessed source tile here");

  CLI::App* map =
      app.add_subcommand("map", "Tile a blend map: a window of the infinite tiled plane");
  add_tile_flags(*map, map_flags);
  add_output_flags(*map, map_out);
  add_map_flags(*map, map_area);

  CLI::App* blend = app.add_subcommand("blend", "Blend two textures through a tiled map");
  add_tile_flags(*blend, blend_flags);
  add_output_flags(*blend, blend_out);
  add_map_flags(*blend, blend_area);
  blend->add_option("--a", bf.a, "Texture where the map is low");
  blend->add_option("--b", bf.b, "Texture where the map is high");
  blend
      ->add_option("--layers", bf.layers,
                   "N-layer form instead of --a/--b: 2-8 textures, comma-separated, from the "
                   "map's lowest values to its highest")
      ->delimiter(',');
  blend->add_option("--thresholds", bf.thresholds,
                    "With --layers: N-1 ascending map values in (0, 1), comma-separated (evenly "
                    "spaced)");
  blend->add_option("--threshold", bf.threshold, "Map value of the transition (0.5)");
  blend->add_option("--softness", bf.softness,
                    "Width of the transition, 0 hard, 1 near linear (0.2)");
  blend->add_flag("--seamless", bf.seamless,
                  "Make each layer repeatable first (colour, periodic component, no low-pass); "
                  "an odd side loses its last pixel");

  CLI::App* splat = app.add_subcommand(
      "splat", "Write a splat (control) map: N layer weights in RGBA, four layers a part");
  add_tile_flags(*splat, splat_flags);
  add_output_flags(*splat, splat_out);
  add_map_flags(*splat, splat_area);
  splat->add_option("--layers", sf.layers, "Layers, 2-8 (4)");
  splat->add_option("--thresholds", sf.thresholds,
                    "N-1 ascending map values in (0, 1), comma-separated (evenly spaced)");
  splat->add_option("--softness", sf.softness, "Width of each transition, 0-1 (0.2)");
  splat->add_option("--part", sf.part, "1: layers 1-4 in R, G, B, A; 2: layers 5-8 (1)");
  splat->add_option("--layer", sf.layer, "One layer's weights alone, as a grayscale map (1-N)");
  splat
      ->add_option("--tiles", sf.tiles,
                   "Height splat instead: 2-8 recipe files, comma-separated, each tile's map "
                   "that layer's height")
      ->delimiter(',');
  splat->add_option("--depth", sf.depth, "Height splat: the blend depth, in (0, 1] (0.2)");

  CLI::App* shade = app.add_subcommand(
      "shade", "Colour a tiled map through a function: marble, wood, clouds, ramp or normal");
  add_tile_flags(*shade, shade_flags);
  add_output_flags(*shade, shade_out);
  add_map_flags(*shade, shade_area);
  shade->add_option("--fn", hf.fn, "ramp | marble | wood | clouds | normal")->required();
  shade->add_option("--stops", hf.stops,
                    "Colour ramp, pos:rrggbb,… ascending in [0, 1] (ramp 0:000000,1:ffffff; "
                    "marble, wood and clouds their own)");
  shade->add_option("--fn-frequency", hf.frequency,
                    "Marble veins / wood rings per tile, 1-256 (marble 4, wood 8)");
  shade->add_option("--strength", hf.strength,
                    "Marble/wood turbulence, normal: height of map value 1 in pixels, 0-1000 "
                    "(marble 1, wood 0.5, normal 4)");
  shade->add_option("--cover", hf.cover, "Clouds: 0 clear sky … 1 overcast (0.5)");
  shade->add_option("--softness", hf.softness, "Clouds: width of the soft threshold, 0-1 (0.5)");
  shade->add_option("--convention", hf.convention, "Normal: opengl (green up) | directx (opengl)");

  CLI::App* score = app.add_subcommand("score", "Print the seam score of an image (its luma)");
  score->add_option("file", score_file, "Image file")->required();

  const std::set<std::string> commands = {"tile", "map", "blend", "splat", "shade", "score"};
  if (argc > 1 && argv[1][0] != '-' && !commands.count(argv[1])) {
    return fail(std::string("unknown command '") + argv[1] +
                "'; use tile, map, blend, splat, shade or score");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(e.what());
  }
  set_codec_limits(kMaxTexturePixels);

  Status s;
  try {
    if (tile->parsed()) {
      set_thread_count(tile_flags.threads);
      s = run_tile(tile_flags, tile_out, variant, source_out);
    } else if (map->parsed()) {
      set_thread_count(map_flags.threads);
      s = run_map(map_flags, map_out, map_area);
    } else if (blend->parsed()) {
      set_thread_count(blend_flags.threads);
      bf.threshold_given = blend->count("--threshold") > 0;
      bf.thresholds_given = blend->count("--thresholds") > 0;
      s = run_blend(blend_flags, blend_out, blend_area, bf);
    } else if (splat->parsed()) {
      set_thread_count(splat_flags.threads);
      for (const char* flag : {"--layers", "--thresholds", "--softness"}) {
        if (splat->count(flag) > 0) sf.threshold_flags_given.push_back(flag);
      }
      sf.depth_given = splat->count("--depth") > 0;
      s = run_splat(splat_flags, splat_out, splat_area, sf);
    } else if (shade->parsed()) {
      set_thread_count(shade_flags.threads);
      s = run_shade(shade_flags, shade_out, shade_area, hf);
    } else {
      s = run_score(score_file);
    }
  } catch (const std::exception& e) {
    s = Status::Internal(std::string("unexpected failure: ") + e.what());
  }
  if (!s.ok()) return fail(s.ToString());
  return 0;
}

}  // namespace blendtile::cli
