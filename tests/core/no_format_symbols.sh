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

found=$(symbols "$core" | grep -E "$pattern" || true)
if [[ -n "$found" ]]; then
  echo "$core has symbols of a file format library:"
  echo "$found" | head -40
  exit 1
fi
count=$(symbols "$core" | wc -l)
# The search itself: the I/O library calls libpng and libdeflate and loads OpenImageIO. (Listed
# once: `grep -q` leaving a pipe early fails the pipe under pipefail, found or not.)
io_symbols=$(symbols "$io")
for expected in png_create_write_struct libdeflate_adler32 dlopen; do
  grep -x "$expected" <<<"$io_symbols" >/dev/null || {
    echo "the check found no '$expected' in $io, where it is: the search is broken"
    exit 1
  }
done
echo "$core: $count symbols, none of libpng, zlib, libdeflate or OpenImageIO"
