// The `blendtile` command line: tile, map, blend, splat and score, with the same recipes as the
// API.
#pragma once

namespace blendtile::cli {

// Runs the command line; returns the process exit status (0 ok, 1 bad input or failure).
// Prints results on stdout and one line per error on stderr. Never throws.
int run(int argc, char** argv);

}  // namespace blendtile::cli
