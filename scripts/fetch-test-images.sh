#!/usr/bin/env bash
# Puts real photographs and textures for the tests into DIR (default build/testdata).
# They come from Debian's python3-skimage package (its data/ folder: photographs such as
# astronaut and coffee, textures such as brick and gravel), unpacked without installing it.
set -euo pipefail
dir=${1:-build/testdata}
images=(astronaut.png camera.png chelsea.png coffee.png rocket.jpg brick.png grass.png gravel.png)
mkdir -p "$dir"
have_all=1
for f in "${images[@]}"; do [[ -s "$dir/$f" ]] || have_all=0; done
if [[ $have_all -eq 1 ]]; then exit 0; fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && apt-get download python3-skimage >/dev/null 2>&1) || {
  apt-get update -qq && (cd "$work" && apt-get download python3-skimage >/dev/null)
}
dpkg-deb -x "$work"/python3-skimage_*.deb "$work/x"
src="$work/x/usr/lib/python3/dist-packages/skimage/data"
for f in "${images[@]}"; do cp "$src/$f" "$dir/$f"; done
echo "fetch-test-images: ${#images[@]} images in $dir"
