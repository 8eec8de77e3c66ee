// The map encoder's fast path against the plain one (encode_rows over render_map_row): the same
// decoded pixels for every layout, read by libpng and by OpenImageIO's reader.
#include "blendtile/map_encode.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "blendtile/tile.h"
#include "test_util.h"

namespace blendtile {
namespace {

Image decoded(const Bytes& png, bool via_openimageio) {
  DecodeOptions o;
  o.png_via_openimageio = via_openimageio;
  Result<Image> img = decode_image(png, o);
  EXPECT_TRUE(img.ok()) << img.status().ToString();
  return img.ok() ? *img : Image();
}

bool same_pixels(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.width() * a.height() * a.channels()) ==
             0;
}

// Walks the chunks of a PNG, checking each chunk's CRC with zlib's (decoders skip IEND's), and
// returns their types in order.
std::vector<std::string> checked_chunks(const Bytes& png) {
  std::vector<std::string> types;
  size_t at = 8;
  while (at + 12 <= png.size()) {
    const uint32_t length = (uint32_t{png[at]} << 24) | (uint32_t{png[at + 1]} << 16) |
                            (uint32_t{png[at + 2]} << 8) | png[at + 3];
    if (at + 12 + length > png.size()) break;
    const unsigned char* typed = png.data() + at + 4;
    const uint32_t crc = static_cast<uint32_t>(crc32(0, typed, 4 + length));
    const unsigned char* c = typed + 4 + length;
    const uint32_t stored =
        (uint32_t{c[0]} << 24) | (uint32_t{c[1]} << 16) | (uint32_t{c[2]} << 8) | c[3];
    types.emplace_back(reinterpret_cast<const char*>(typed), 4);
    EXPECT_EQ(stored, crc) << "chunk " << types.back();
    at += 12 + length;
  }
  EXPECT_EQ(at, png.size()) << "bytes after the last whole chunk";
  return types;
}

struct Layout {
  int tile, variants, width, height;
  int64_t x, y;
  int bits, compression;
};

TEST(MapEncode, FastPathDecodesToThePlainPathsPixels) {
  for (const Layout& l :
       {Layout{32, 1, 256, 64, 0, 0, 8, 1}, Layout{32, 4, 300, 77, -45, 13, 8, 1},
        Layout{64, 3, 1000, 130, 1 << 20, -(1 << 20) - 7, 16, 6}, Layout{16, 2, 32, 40, 5, 5, 8, 9},
        Layout{128, 4, 2048, 300, 77, 0, 8, 1}}) {
    TileRecipe r;
    r.width = r.height = l.tile;
    r.variants = l.variants;
    r.border = std::max(1, l.tile / 8);
    Result<TileSet> set = make_tiles(r, nullptr);
    ASSERT_TRUE(set.ok()) << set.status().ToString();
    const MapOptions map{l.width, l.height, l.x, l.y, 9};
    EncodeOptions e;
    e.bits = l.bits;
    e.compression = l.compression;
    ASSERT_TRUE(map_fast_path_applies(set->variants, map, e)) << l.width;
    Result<Bytes> fast = encode_map(set->variants, map, e);
    Result<Bytes> plain = encode_rows(
        map.width, map.height, 1,
        [&](int y, float* row) { render_map_row(set->variants, map, y, row); }, e);
    ASSERT_TRUE(fast.ok() && plain.ok());
    const std::vector<std::string> chunks = checked_chunks(*fast);
    ASSERT_GE(chunks.size(), 3u);
    EXPECT_EQ(chunks.front(), "IHDR");
    EXPECT_EQ(chunks.back(), "IEND");
    const Image reference = decoded(*plain, false);
    EXPECT_TRUE(same_pixels(decoded(*fast, false), reference)) << "libpng, width " << l.width;
    EXPECT_TRUE(same_pixels(decoded(*fast, true), reference)) << "OpenImageIO, width " << l.width;
    std::printf("  %dx%d of %d² x%d, %d bits: fast %zu bytes, plain %zu bytes\n", l.width, l.height,
                l.tile, l.variants, l.bits, fast->size(), plain->size());
  }
}

// Samples kept with the tiles give the bytes the variants alone give; samples of another depth
// or of other tiles are not used.
TEST(MapEncode, StoredSamplesGiveTheVariantsBytes) {
  TileRecipe r;
  r.width = r.height = 32;
  r.variants = 3;
  r.border = 4;
  TileSet set = *make_tiles(r, nullptr);
  TileRecipe other = r;
  other.width = other.height = 16;
  other.border = 2;
  const TileSet small = *make_tiles(other, nullptr);
  const MapOptions map{200, 90, -7, 3, 5};
  for (int bits : {8, 16}) {
    EncodeOptions e;
    e.bits = bits;
    const Bytes expected = *encode_map(set.variants, map, e);
    for (const auto& [samples, what] :
         {std::pair{store_map_samples(set.variants, bits), "its own"},
          std::pair{store_map_samples(set.variants, 24 - bits), "another depth's"},
          std::pair{store_map_samples(small.variants, bits), "smaller tiles'"}}) {
      Result<Bytes> got = encode_map(set.variants, &samples, map, e);
      ASSERT_TRUE(got.ok()) << what;
      EXPECT_TRUE(*got == expected) << bits << " bits, with " << what << " samples";
    }
  }
  EncodeOptions bad;
  bad.bits = 12;
  const MapSamples own = store_map_samples(set.variants, 8);
  EXPECT_EQ(encode_map(set.variants, &own, map, bad).status().field(), "bits");
  // Depths PNG maps do not have, no tiles and tiles of two sizes give no rows.
  EXPECT_TRUE(store_map_samples(set.variants, 12).raw.empty());
  EXPECT_TRUE(store_map_samples({}, 8).raw.empty());
  const std::vector<Plane> mixed = {set.variants[0], small.variants[0]};
  EXPECT_TRUE(store_map_samples(mixed, 8).raw.empty());
}

TEST(MapEncode, OtherCasesTakeThePlainPath) {
  TileRecipe r;
  r.width = r.height = 64;
  const TileSet set = *make_tiles(r, nullptr);
  EncodeOptions png;
  EXPECT_TRUE(map_fast_path_applies(set.variants, {128, 8, 0, 0, 0}, png));
  EXPECT_FALSE(map_fast_path_applies(set.variants, {127, 8, 0, 0, 0}, png));  // under two tiles
  EncodeOptions stored = png;
  stored.compression = 0;
  EXPECT_FALSE(map_fast_path_applies(set.variants, {128, 8, 0, 0, 0}, stored));
  EncodeOptions tiff = png;
  tiff.format = Format::kTiff;
  EXPECT_FALSE(map_fast_path_applies(set.variants, {128, 8, 0, 0, 0}, tiff));
  // The plain path still gives the map.
  Result<Bytes> t = encode_map(set.variants, {128, 8, 0, 0, 0}, tiff);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(decoded(*t, false).width(), 128);
}

TEST(MapEncode, BadOptionsAreRefusedOnBothPaths) {
  TileRecipe r;
  r.width = r.height = 32;
  const TileSet set = *make_tiles(r, nullptr);
  EncodeOptions e;
  e.bits = 12;
  EXPECT_EQ(encode_map(set.variants, {256, 8, 0, 0, 0}, e).status().field(), "bits");
  e.bits = 8;
  e.compression = 11;
  EXPECT_EQ(encode_map(set.variants, {256, 8, 0, 0, 0}, e).status().field(), "compression");
  e.compression = 6;
  e.map_deflate_block_symbols = 100;
  EXPECT_EQ(encode_map(set.variants, {256, 8, 0, 0, 0}, e).status().field(),
            "map_deflate_block_symbols");
}

// The deflate block size is the caller's: other blocks, other bytes, the same pixels.
TEST(MapEncode, DeflateBlockSizeChangesBytesNotPixels) {
  TileRecipe r;
  r.width = r.height = 64;
  r.variants = 3;
  r.border = 8;
  const TileSet set = *make_tiles(r, nullptr);
  const MapOptions map{640, 200, 5, -9, 2};
  EncodeOptions e;
  const Bytes standard = *encode_map(set.variants, map, e);
  e.map_deflate_block_symbols = 1024;
  const Bytes small_blocks = *encode_map(set.variants, map, e);
  EXPECT_NE(standard, small_blocks);
  EXPECT_TRUE(same_pixels(decoded(small_blocks, false), decoded(standard, false)));
}

}  // namespace
}  // namespace blendtile
