// Makes the default Perlin tile with the installed maths library alone and writes its samples as
// raw little-endian float32 (the CLI's .f32), with its seam scores on stdout: a program that
// embeds the maths and brings its own file formats.
#include <cstdio>

#include "blendtile/tile.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: core_consumer TILE.f32\n");
    return 2;
  }
  const blendtile::TileRecipe recipe;  // every default: 256², Perlin, seed 0
  blendtile::Result<blendtile::TileSet> tiles = blendtile::make_tiles(recipe, nullptr);
  if (!tiles.ok()) {
    std::fprintf(stderr, "make_tiles: %s\n", tiles.status().ToString().c_str());
    return 1;
  }
  const blendtile::Plane& tile = tiles->variants[0];
  std::FILE* out = std::fopen(argv[1], "wb");
  if (out == nullptr) return 1;
  const size_t written = std::fwrite(tile.data(), sizeof(float), tile.size(), out);
  if (std::fclose(out) != 0 || written != tile.size()) return 1;
  std::printf("seam score %.3f -> %.3f\n", tiles->metrics.seam_score_source,
              tiles->metrics.seam_score);
  return 0;
}
