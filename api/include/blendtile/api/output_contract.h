// The output contract: the version of the bytes every recipe and query stand for. It is part of
// every recipe's canonical form (so of every tile id) and of every ETag, so a change of bytes
// reaches clients as new ids and new ETags instead of different bytes under an immutable URL.
#pragma once

namespace blendtile::api {

// Bump when any byte an existing recipe or query gives could change: the algorithm, an encoder's
// settings, or a library under them (zlib at any level, libpng, libjpeg, libtiff, OpenImageIO,
// OpenEXR). tests/golden/hashes.txt holds the SHA-256 of outputs this version stands for; the
// golden test fails on any change and says to bump this and regenerate the file.
inline constexpr int kOutputContractVersion = 5;

}  // namespace blendtile::api
