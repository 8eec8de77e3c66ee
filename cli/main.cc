#include "cli.h"

int main(int argc, char** argv) { return blendtile::cli::run(argc, argv); }
