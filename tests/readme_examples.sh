#!/usr/bin/env bash
# Runs every ```sh example block of the README, as written, in a scratch folder where
# texture.png, a.png and b.png exist and `blendtile` is the built binary. Fails on the first error.
#   tests/readme_examples.sh README.md BIN_DIR TESTDATA_DIR
set -euo pipefail
readme=$1 bin_dir=$2 data=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$data/astronaut.png" "$work/texture.png"
cp "$data/brick.png" "$work/a.png"
cp "$data/coffee.png" "$work/b.png"
awk '/^```sh example/{on=1; n++; next} /^```/{on=0} on{print > (dir "/block" n ".sh")}' dir="$work" "$readme"
shopt -s nullglob
blocks=("$work"/block*.sh)
[[ ${#blocks[@]} -gt 0 ]] || { echo "no example blocks in $readme"; exit 1; }
cd "$work"
for b in "${blocks[@]}"; do
  echo "== $(basename "$b")"
  PATH="$bin_dir:$PATH" bash -euxo pipefail "$b"
done
echo "${#blocks[@]} example block(s) ran"
