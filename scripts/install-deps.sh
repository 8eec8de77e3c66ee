#!/usr/bin/env bash
# Installs everything blendtile needs to build, test and benchmark, from Debian's packages.
# Used by the README, .ci/run and docker/Dockerfile. Idempotent; needs root (or sudo).
#   scripts/install-deps.sh          build + test dependencies
#   scripts/install-deps.sh --bench  also the tools the benchmarks compare against
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libopenimageio-dev openimageio-tools libkissfft-dev nlohmann-json3-dev libcli11-dev
  libcpp-httplib-dev libspdlog-dev libssl-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  clang-format curl jq
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libvips-tools hyperfine wrk nginx-light libnoise-dev time)
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
