#!/usr/bin/env bash
# The maths library knows no file format: nm of it shows no libpng, zlib, libdeflate or
# OpenImageIO symbol (nor dlopen, the codec module's loader), defined or undefined. Run on the I/O
# library too, where the same search must find them, so that a search that can find nothing fails.
#   no_format_symbols.sh libblendtile_core.a libblendtile_io.a
set -euo pipefail
core=$1
io=$2
# C symbols of each library (zlib's as zlib names them), and any C++ symbol in OpenImageIO's
# namespace (OIIO is the macro for OpenImageIO_vX_Y).
pattern='^(png_|libdeflate_|deflate|inflate|crc32|adler32|compress|uncompress|zlibVersion|zError|gz[a-z]|dlopen|dlsym)|OpenImageIO|OIIO'

symbols() { nm -P "$1" | awk 'NF >= 2 && $2 ~ /^[A-Za-z]$/ { print $1 }' | sort -u; }

# Listed once into variables: grep -q on a pipe exits at its first match, and under pipefail the
# writer's SIGPIPE would fail the search on a large archive (the sanitized ones).
core_symbols=$(symbols "$core")
io_symbols=$(symbols "$io")
found=$(grep -E "$pattern" <<<"$core_symbols" || true)
if [[ -n "$found" ]]; then
  echo "$core has symbols of a file format library:"
  echo "$found" | head -40
  exit 1
fi
count=$(wc -l <<<"$core_symbols")
# The search itself: the I/O library calls libpng and libdeflate and loads OpenImageIO.
for expected in png_create_write_struct libdeflate_adler32 dlopen; do
  grep -qx "$expected" <<<"$io_symbols" || {
    echo "the check found no '$expected' in $io, where it is: the search is broken"
    exit 1
  }
done
echo "$core: $count symbols, none of libpng, zlib, libdeflate or OpenImageIO"
