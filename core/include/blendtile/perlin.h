// Periodic Perlin gradient noise and its fBm sum (docs/design.md §2.4): every octave has a whole
// number of lattice cells across the tile and gradients hashed from the lattice point modulo that
// count, so each octave, and so the sum, tiles exactly. Thread-safe; deterministic for any thread
// count.
#pragma once

#include <cstdint>

#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

struct PerlinOptions {
  int frequency = 4;   // lattice cells across the tile's width for octave 0, ≥ 1
  int octaves = 5;     // 1 … 16
  int lacunarity = 2;  // integer ≥ 2 (≤ 8), so every octave tiles
  double gain = 0.5;   // amplitude ratio between octaves, in (0, 1]
  uint64_t seed = 0;
};

// Ok, or the first out-of-range field named.
Status validate(const PerlinOptions& options);

// Lattice cells of octave `octave` along each axis of a width×height tile: frequency·lacunarity^o
// across the width, and across the height the same scaled by height/width (at least 1), so cells
// stay square where the aspect ratio allows.
int perlin_cells_x(const PerlinOptions& options, int octave);
int perlin_cells_y(const PerlinOptions& options, int octave, int width, int height);

// One octave of gradient noise at lattice coordinates (u, v), periodic with period (cells_x,
// cells_y): the plain, per-point definition. Roughly in [-0.71, 0.71].
float perlin_noise(double u, double v, int cells_x, int cells_y, uint64_t octave_seed);

// The seed of octave o's gradients.
uint64_t perlin_octave_seed(uint64_t seed, int octave);

// Σ_o gain^o · noise_o sampled at pixel centres ((x + 0.5)·cells_x/W, (y + 0.5)·cells_y/H).
// Raw values (not normalized). Fails on invalid options or a size outside [2, 65536].
Result<Plane> perlin_fbm(const PerlinOptions& options, int width, int height);

}  // namespace blendtile
