#!/usr/bin/env bash
# The container's runtime stages install only `scripts/install-deps.sh --runtime` (the full image)
# or `--runtime-slim` (PNG only: the binaries without the OpenImageIO module). Checks that every
# shared library the given binaries load directly comes from a package on that list, or from one
# every Debian image has (apt itself needs them).
#   runtime_libs_test.sh INSTALL_DEPS MODE BINARY…     MODE: --runtime or --runtime-slim
set -euo pipefail
install_deps=$1 mode=$2
shift 2
mapfile -t allowed < <("$install_deps" "$mode" --print)
allowed+=(libc6 libgcc-s1 libstdc++6)

status=0
for binary in "$@"; do
  resolved=$(ldd "$binary")
  while read -r lib; do
    path=$(awk -v lib="$lib" '$1 == lib { print $3 }' <<<"$resolved" | head -1)
    [[ -n "$path" && -e "$path" ]] || { echo "$binary: $lib does not resolve"; status=1; continue; }
    package=$(dpkg -S "$path" 2>/dev/null || dpkg -S "$(readlink -f "$path")" 2>/dev/null || true)
    package=${package%%:*}
    if [[ -z "$package" ]]; then
      echo "$binary: $lib ($path) belongs to no package"
      status=1
    elif [[ " ${allowed[*]} " != *" $package "* ]]; then
      echo "$binary: $lib comes from $package, which install-deps.sh $mode does not install"
      status=1
    else
      echo "$(basename "$binary"): $lib from $package"
    fi
  done < <(readelf -d "$binary" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
done
exit $status
