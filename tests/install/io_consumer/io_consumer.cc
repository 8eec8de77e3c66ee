// Makes the default Perlin tile with the installed library, writes it and a 1024x512 map of it
// as PNG and prints its seam scores: what a game tool embedding blendtile would do first.
#include <cstdio>

#include "blendtile/codec.h"
#include "blendtile/map_encode.h"
#include "blendtile/tile.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: io_consumer TILE.png MAP.png\n");
    return 2;
  }
  const blendtile::TileRecipe recipe;  // every default: 256², Perlin, seed 0
  blendtile::Result<blendtile::TileSet> tiles = blendtile::make_tiles(recipe, nullptr);
  if (!tiles.ok()) {
    std::fprintf(stderr, "make_tiles: %s\n", tiles.status().ToString().c_str());
    return 1;
  }
  blendtile::Result<blendtile::Bytes> png = blendtile::encode_plane(tiles->variants[0], {});
  if (!png.ok()) return 1;
  if (!blendtile::write_file(argv[1], *png).ok()) return 1;
  const blendtile::MapOptions map{1024, 512, 0, 0, 0};
  blendtile::Result<blendtile::Bytes> map_png = blendtile::encode_map(tiles->variants, map, {});
  if (!map_png.ok() || !blendtile::write_file(argv[2], *map_png).ok()) return 1;
  std::printf("seam score %.3f -> %.3f\n", tiles->metrics.seam_score_source,
              tiles->metrics.seam_score);
  return 0;
}
